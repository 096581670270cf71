"""The one exception type for bad input: its message is the single sentence a user sees."""


class InputError(Exception):
    """Bad input from a file or the command line; the message names the file, the place and the rule."""
