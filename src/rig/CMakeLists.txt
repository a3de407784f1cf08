# rig: skeleton, alignment, binding, forward kinematics, posing, the rig directory.
splatrig_add_module(rig DEPS splatrig_core splatrig_io)
# lbs_block.cpp's block Newton loop vectorises only when sqrt need not set errno and a division
# under a select may be computed anyway (its argument is a sum of squares; nothing here reads
# errno or traps on floating-point exceptions). Neither option changes a result.
set_source_files_properties(lbs_block.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
