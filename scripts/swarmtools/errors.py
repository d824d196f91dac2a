"""The one error type of the swarm tools."""


class Fail(Exception):
    """One-line error for stderr; `code` is the exit status."""

    def __init__(self, msg, code=1):
        super().__init__(msg)
        self.code = code
