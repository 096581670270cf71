"""Sub-commands of `python -m ergimit`, one module each (see ergimit/cli.py)."""
