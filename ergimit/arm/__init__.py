"""The robot-arm test bed (paper §IV): a pybullet Franka Panda moving its end effector in a plane at z_d.

- tasks.py: the reaching and cleaning layouts (workspace = ergodic domain, obstacle, target, ...)
- sim.py: the pybullet scene, IK and joint control (`ArmSim`)
- teleop.py: keyboard teleoperation and the demonstration file format (`load_demos`)
- operator.py: the scripted keyboard operator and the paper's demonstration sets (`demo_set`)
- execute.py: run a planned [x, y] path on the arm (`execute_plan`)
- scores.py: the reaching and cleaning scores from what the arm measured (`score`)

pybullet is imported by sim.py, so import the submodules you need.
"""
