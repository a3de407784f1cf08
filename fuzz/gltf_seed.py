#!/usr/bin/env python3
"""Writes a tiny GLB motion clip (3 Mixamo-named nodes, one rotation channel, two keys) as a
seed for fuzz_gltf_clip, and the same as glTF JSON with a data: URI buffer:
fuzz/gltf_seed.py OUT.glb OUT.gltf"""
import base64, json, struct, sys

times = struct.pack('<2f', 0.0, 1.0)
rot = struct.pack('<8f', 0, 0, 0, 1, 0, 0, 0.38268343, 0.92387953)
binary = times + rot
doc = {
    'asset': {'version': '2.0'},
    'scene': 0, 'scenes': [{'nodes': [0]}],
    'nodes': [{'name': 'mixamorig:Hips', 'translation': [0, 0.9, 0], 'children': [1]},
              {'name': 'mixamorig:LeftUpLeg', 'translation': [0.1, -0.05, 0], 'children': [2]},
              {'name': 'mixamorig:LeftLeg', 'translation': [0, -0.42, 0]}],
    'skins': [{'joints': [0, 1, 2]}],
    'buffers': [{'byteLength': len(binary)}],
    'bufferViews': [{'buffer': 0, 'byteOffset': 0, 'byteLength': 8},
                    {'buffer': 0, 'byteOffset': 8, 'byteLength': 32}],
    'accessors': [{'bufferView': 0, 'componentType': 5126, 'count': 2, 'type': 'SCALAR',
                   'min': [0], 'max': [1]},
                  {'bufferView': 1, 'componentType': 5126, 'count': 2, 'type': 'VEC4'}],
    'animations': [{'name': 'kick', 'samplers': [{'input': 0, 'output': 1}],
                    'channels': [{'sampler': 0, 'target': {'node': 1, 'path': 'rotation'}}]}],
}
text = json.dumps(doc).encode()
text += b' ' * (-len(text) % 4)
body = struct.pack('<I4s', len(text), b'JSON') + text + struct.pack('<I4s', len(binary), b'BIN\0') + binary
with open(sys.argv[1], 'wb') as f:
    f.write(struct.pack('<4sII', b'glTF', 2, 12 + len(body)) + body)
doc['buffers'][0]['uri'] = 'data:application/octet-stream;base64,' + base64.b64encode(binary).decode()
with open(sys.argv[2], 'w') as f:
    json.dump(doc, f)
