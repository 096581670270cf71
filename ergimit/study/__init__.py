"""The cart-pole study: the raw format, validation, import, simulated participants, selection."""
