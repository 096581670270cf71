# The study's cart-pendulum (haptic rig of the RSS 2018 / IJRR 2020 studies; parameters from the
# lab's public ROS simulator fitzsi28/trep_omni_cart; the model is in docs/method.md §4).
system: cartpole
mass: 0.1               # kg, pendulum mass
length: 2.0             # m, pendulum length
damping: 0.1            # B, rotational damping
gravity: 9.81           # m/s^2
accel_limit: 20.0       # m/s^2, |u| = |x_c_ddot| limit
speed_limit: 7.0        # m/s, |x_c_dot| limit
track_half_length: 5.0  # m, the cart stays in |x_c| <= this
sample_rate: 60.0       # Hz
