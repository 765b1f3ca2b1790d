"""Placeholder replaced by the training commands."""

import argparse
from typing import Any


def add_commands(commands: Any) -> None:
    del commands
    _ = argparse
