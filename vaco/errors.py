"""User-facing errors.

Everything a user can get wrong (a missing file, a bad key, a config typo) raises `VacoError`
with a one-line message naming the problem and the fix. The CLI prints it without a traceback
and exits non-zero; library callers can catch it.
"""


class VacoError(Exception):
    """A problem with the user's input, stated in one line with its fix."""
