"""Teach it yourself: a cart-pole you drive (keyboard, mouse or joystick) that runs the study protocol.

`cartpole.py` is the recorder (protocol, physics, input devices, the real-time loop), `render.py`
draws the cart-pole and its HUD, `replay.py` plays a recorded attempt back or writes it as GIF/MP4.
pygame is imported by those modules only, so `import ergimit.recorder` stays light.
"""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # no greeting on stdout when pygame is imported
