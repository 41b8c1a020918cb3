#!/usr/bin/python3
"""sweep_h5cmp.py A.h5 B.h5 — compare two tsim HDF5 files object by object (datasets:
shape, dtype, values bit for bit; attributes; the set of names), ignoring timing
metadata: the /tsim `created` attribute and the /tsim/sweep/timing group.
Prints "same" (exit 0) or the differences (exit 1)."""
import sys

import h5py
import numpy as np

IGNORE_ATTRS = {("/tsim", "created")}
IGNORE_PREFIX = ("/tsim/sweep/timing",)


def collect(path):
    objs = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            full = "/" + name
            if full.startswith(IGNORE_PREFIX):
                return
            attrs = {k: v for k, v in obj.attrs.items() if (full, k) not in IGNORE_ATTRS}
            if isinstance(obj, h5py.Dataset):
                objs[full] = ("dataset", obj.dtype.str, obj.shape, obj[()], attrs)
            else:
                objs[full] = ("group", None, None, None, attrs)
        root_attrs = {k: v for k, v in f.attrs.items()}
        objs["/"] = ("group", None, None, None, root_attrs)
        f.visititems(visit)
    return objs


def same_value(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if a.dtype.kind == "f":
            return a.tobytes() == b.tobytes()
        return bool(np.all(a == b))
    return a == b


def main():
    a, b = collect(sys.argv[1]), collect(sys.argv[2])
    diffs = []
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            diffs.append("%s only in %s" % (name, sys.argv[1] if name in a else sys.argv[2]))
            continue
        ka, kb = a[name], b[name]
        if ka[:3] != kb[:3]:
            diffs.append("%s: kind/dtype/shape %s vs %s" % (name, ka[:3], kb[:3]))
            continue
        if ka[0] == "dataset" and not same_value(ka[3], kb[3]):
            diffs.append("%s: values differ" % name)
        if set(ka[4]) != set(kb[4]):
            diffs.append("%s: attributes %s vs %s" % (name, sorted(ka[4]), sorted(kb[4])))
        else:
            for k in ka[4]:
                if not same_value(ka[4][k], kb[4][k]):
                    diffs.append("%s: attribute %s differs" % (name, k))
    if diffs:
        print("\n".join(diffs[:20]))
        return 1
    print("same")
    return 0


if __name__ == "__main__":
    sys.exit(main())
