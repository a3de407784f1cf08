splatrig_add_module(render DEPS splatrig_core splatrig_io)
# The tiled blender (four-lane vectors) and the reference (scalar) must round alike, bit for bit
# (renderer.h): no fused multiply-adds in one and not the other on FMA targets (arm64,
# -march=native). On baseline x86-64 the code is the same with and without it.
target_compile_options(splatrig_render PRIVATE -ffp-contract=off)
