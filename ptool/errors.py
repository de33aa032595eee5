"""The one exception type for errors a user can cause."""


class PtoolError(ValueError):
    """Bad input a user can fix: the message says what was wrong and what to do."""
