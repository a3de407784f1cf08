# eval: measuring against ground truth — rig joints against true joints (rig_eval.h), the shared
# ground-truth avatars' reader, the GT posed clouds,
# and how closely our binding, weights and skinning follow them.
splatrig_add_module(eval DEPS splatrig_core splatrig_io splatrig_render splatrig_rig splatrig_autorig)
