# Rig profile: which recordings of a rig hold the state, and how their fields map to the study's columns.
# This one is the trep_omni_cart cart-pendulum (Phantom Omni stylus, trep simulator at 60 Hz): its ROS bags
# and the `rostopic echo -p` exports made from them. docs/rigs.md describes every key.
name: trep_omni_cart
state:
  topic: /trep_sys            # trep_omni_cart/trepsys, its definition embedded in the bag
  clock: sys_time             # simulation clock, s; where it falls back a new trial starts
  # message layouts, first match wins: study column -> message field (NAME or NAME[i])
  layouts:
    - {theta: "q[0]", x: "q[1]", theta_dot: "dq[0]", x_dot: "dq[1]", u_rig: "u[0]"}
    - {theta: theta, x: y, theta_dot: dtheta, x_dot: dy}
  # the rig's cart axis points the other way than the plant's
  sign: {x: -1, x_dot: -1, u_rig: 1}
start:                        # the stylus button the operator presses to start an attempt
  topic: /omni1_button
  field: grey_button
  value: 1
files:
  bags: ["*.bag"]                         # ROS 1 bags; ROS 2 bags are folders with metadata.yaml
  exports: ["*_trep.txt", "*.csv"]        # rostopic echo -p of the state topic (field.NAME columns)
  export_suffix: _trep                    # NAME_trep.txt is the export of NAME.bag
  other_topics: ["*_cart.txt", "*_mass.txt", "*_ff.txt"]   # exports of /cart_point, /mass_point, /omni1_force_feedback
