# motion: motions (motion.json, interpolation), played on a rig (animation.h), and motion
# transfer — BVH mocap, glTF animation clips, pose tracks from video, retargeting onto the rig.
splatrig_add_module(motion DEPS splatrig_core splatrig_io splatrig_render splatrig_pose splatrig_rig
                    TinyGLTF::TinyGLTF)
