# Mean hand speed of BVH files as Blender's own BVH importer reads them: an independent
# check of Emotune's forward kinematics and motion metrics (docs/EVALUATION.md "Motion").
#   blender -b --python scripts/blender_hand_speed.py -- wave.bvh walk.bvh
# Prints one line "RESULT {json}": per file the frame rate, frame count and each hand's mean
# speed in the file's units per second. Blender 3.4's importer opens files with mode 'rU',
# which Python 3.11 refuses, so open() is wrapped to drop the 'U'.
import builtins, sys, json
_open = builtins.open
def patched(file, mode='r', *a, **k):
    return _open(file, mode.replace('U', ''), *a, **k)
builtins.open = patched
import bpy
out = {}
for name in sys.argv[sys.argv.index('--') + 1:]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=name, global_scale=1.0, rotate_mode='NATIVE', axis_forward='-Z', axis_up='Y',
                            update_scene_fps=True, update_scene_duration=True)
    arm = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE'][0]
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    positions = {b: [] for b in ('Hand_L', 'Hand_R')}
    first, last = (int(round(v)) for v in arm.animation_data.action.frame_range)
    for f in range(first, last + 1):
        scene.frame_set(f)
        for b in positions:
            p = arm.matrix_world @ arm.pose.bones[b].head
            positions[b].append((p.x, p.y, p.z))
    speeds = {}
    for b, ps in positions.items():
        d = [sum((a - c) ** 2 for a, c in zip(ps[i + 1], ps[i])) ** 0.5 * fps for i in range(len(ps) - 1)]
        speeds[b] = sum(d) / len(d)
    out[name] = {'fps': fps, 'frames': len(positions['Hand_L']), 'mean_speed_units': speeds}
print('RESULT ' + json.dumps(out))
