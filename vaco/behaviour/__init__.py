"""Behaviour policies for recording datasets: online SAC with snapshots (issue 5, in progress)."""
