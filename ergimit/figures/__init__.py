"""Figures of ergimit: one style for every plot (`style`), and the cart-pole study's figures (`cartpole`)."""
