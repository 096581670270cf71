# Keep-out regions for `python -m ergimit reconstruct TASK --safety docs/examples/keep-out.yaml`
# (control barrier functions; the format is in docs/engine.md, "Safety sets").
# Here: the cart-pole's cart stays out of the last 2 m of the track's right half.
alpha: 0.5
keep_out:
  - box: {lo: {x: 3.0}, hi: {x: 6.0}}
