# autorig: the automatic rig — orientation, skeleton from renders (multi-view triangulation or
# the paper's single view), joint centring
# (its accuracy against ground truth is eval/rig_eval.h).
splatrig_add_module(autorig DEPS splatrig_core splatrig_io splatrig_render splatrig_pose splatrig_rig)
