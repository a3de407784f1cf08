# rig: skeleton, alignment, binding, forward kinematics, posing, the rig directory.
splatrig_add_module(rig DEPS splatrig_core splatrig_io)
# lbs_block.cpp's block Newton loop vectorises only when sqrt need not set errno and a division
# under a select may be computed anyway (its argument is a sum of squares; nothing here reads
# errno or traps on floating-point exceptions); so do the distances to every bone at once
# (part_model.h) in the contact binding and the part model's fit. Neither option changes a
# result.
set_source_files_properties(lbs_block.cpp contact_binding.cpp part_model.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
