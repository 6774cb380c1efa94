"""C++ <-> Python wire compatibility of the generated cplslam LCM types.

Usage: python_types_test.py CODEC_TOOL WORKDIR   (PYTHONPATH must hold the
generated Python package, see lcmtypes/CMakeLists.txt). The generated
modules need only the standard library; if the `lcm` module (PyPI wheel) is
importable, a memq:// publish/subscribe round trip is checked as well.
"""
import os
import subprocess
import sys

import cplslam


def reference_batch():
    b = cplslam.measurement_batch_t()
    b.utime = 1700000000000001
    p = cplslam.pose_measurement_t()
    p.utime, p.source, p.sequence, p.from_id, p.to_id = 11, 2, 3, 4, 5
    p.dx, p.dy, p.dtheta = 1.5, -2.25, 0.125
    p.information = [100.0 + i for i in range(6)]
    l = cplslam.landmark_measurement_t()
    l.utime, l.source, l.sequence, l.pose_id, l.landmark_id = 12, 2, 4, 5, 6
    l.dx, l.dy = 0.5, 0.75
    l.information = [7.0, 8.0, 9.0]
    b.num_poses, b.poses = 1, [p]
    b.num_landmarks, b.landmarks = 1, [l]
    return b


def main():
    codec, workdir = sys.argv[1], sys.argv[2]
    os.makedirs(workdir, exist_ok=True)
    failures = []

    subprocess.run([codec, "encode", workdir], check=True)
    with open(os.path.join(workdir, "cpp_batch.bin"), "rb") as f:
        cpp_batch = f.read()
    b = cplslam.measurement_batch_t.decode(cpp_batch)
    if b.encode() != reference_batch().encode():
        failures.append("C++ batch differs from the Python encoding of the same values")
    if list(b.poses[0].information) != [100.0 + i for i in range(6)]:
        failures.append("information order lost")
    with open(os.path.join(workdir, "cpp_map.bin"), "rb") as f:
        m = cplslam.certified_map_t.decode(f.read())
    if (list(m.pose_ids), list(m.theta), list(m.landmark_ids), m.certified,
            m.newest_sequence) != ([10, 11], [0.0, -1.5], [20], True, 4):
        failures.append("certified_map_t decoded wrongly: %r" % ((m.pose_ids, m.theta),))
    if (m.relaxation_exactness, cplslam.certified_map_t.EXACTNESS_NOT_EXACT) != (2, 2):
        failures.append("certified_map_t.relaxation_exactness decoded as %r" % (m.relaxation_exactness,))

    with open(os.path.join(workdir, "py_batch.bin"), "wb") as f:
        f.write(reference_batch().encode())
    subprocess.run([codec, "check", workdir], check=True)

    try:
        import lcm  # PyPI wheel; optional
    except ImportError:
        print("lcm Python module not installed: memq round trip not checked")
    else:
        lc = lcm.LCM("memq://")
        got = []
        lc.subscribe("CPLSLAM_BATCH", lambda ch, data: got.append(data))
        lc.publish("CPLSLAM_BATCH", reference_batch().encode())
        lc.handle_timeout(1000)
        if len(got) != 1 or cplslam.measurement_batch_t.decode(got[0]).poses[0].to_id != 5:
            failures.append("memq publish/subscribe round trip failed")
        else:
            print("memq round trip with the lcm module: ok")

    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("OK: C++ and Python encodings agree")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
