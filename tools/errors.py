"""The one exception type for a user's mistake on the command line.

Raised anywhere under ``tools``; :func:`tools.cli.main` prints its message as one line and
exits with status 2, never a traceback.
"""


class UsageError(Exception):
    """Bad input from the user: unknown scenario or key, malformed value, bad bus spec..."""
