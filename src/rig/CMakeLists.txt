# rig: skeleton, alignment, binding, forward kinematics, posing, motions, the rig directory.
splatrig_add_module(rig DEPS splatrig_core splatrig_io)
