# handoff: the rigged avatar leaving splatrig for engines and viewers — the animated glTF export.
splatrig_add_module(handoff DEPS splatrig_core splatrig_io splatrig_rig)
