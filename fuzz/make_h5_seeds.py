#!/usr/bin/python3
# Writes small native-HDF5 seeds for fuzz_native_h5 into corpus/native_h5:
# only what read_native_summary reads (no /VTKHDF), in both HDF5 layouts
# (earliest and latest file format), so mutations stay cheap. Debian's
# python3 (h5py). The real output seed is `immerse refine --cartesian
# 0,0,0,1,1,1 --cells 2,2,2 -o cartesian_2x2x2.h5`.
import os
import h5py
import numpy as np

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "native_h5")


def fixed(s):
    return np.bytes_(s.encode())


def write(name, libver, quad2quad=False):
    with h5py.File(os.path.join(out, name), "w", libver=libver) as f:
        f.attrs["format"] = fixed("immerse")
        f.attrs["version"] = np.int64(1)
        f.attrs["config"] = fixed("[background]\n")
        f.create_dataset("nodes/xyz", data=np.zeros((4, 3)))
        f.create_dataset("cells/type", data=np.array([4, 5], np.uint8))
        f.create_dataset("cells/level", data=np.array([0, 1], np.int8))
        f.create_dataset("boundary/tag", data=np.array([1, 2, 2], np.int32))
        f.create_dataset("boundary/patch_tag", data=np.array([1, 2], np.int32))
        f.create_dataset("boundary/patch_name", data=np.array([b"wall", b"inlet"], "S5"))
        kinds = ["tri4tri", "quad4quad"] + (["quad2quad"] if quad2quad else [])
        for k in kinds:
            f.create_dataset(f"interfaces/{k}/master", data=np.zeros((1, 2), np.int64))


def write_huge(name):
    # A valid HDF5 file of a few KiB whose /cells/type claims 2^36 values
    # (chunked, never written: HDF5 returns the fill value). The reader used
    # to allocate 64 GiB for it before reading; now it is "larger than the file".
    write(name, "latest")
    with h5py.File(os.path.join(out, name), "a") as f:
        del f["cells/type"]
        f.create_dataset("cells/type", shape=(2**36,), dtype=np.uint8, chunks=(1024,))


write("minimal_earliest.h5", "earliest")
write("minimal_latest.h5", "latest", quad2quad=True)
write_huge("crash_huge_unwritten_dataset.h5")
