#!/usr/bin/env python3
"""Second oracle for the FP32 unit benches: Berkeley SoftFloat (softfloatpy, RISC-V
specialization: canonical NaN 0x7FC00000, as ours) with tininess after rounding.

  softfloat_check.py SAMPLES_DIR     checks every SAMPLES_DIR/*.txt line
                                     (op a b result flags, hex), written by the benches

Exit 0 when every result and flag agrees, 1 on a mismatch, 77 (skipped) when
softfloatpy is not installed or there are no samples.
"""
import glob
import os
import struct
import sys


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) == 2 else 2
    try:
        import softfloatpy as sf
    except ImportError:
        print("softfloat_check: softfloatpy is not installed: skipped")
        return 77
    sf.set_tininess_mode(sf.TininessMode.AFTER_ROUNDING)
    sf.set_rounding_mode(sf.RoundingMode.NEAR_EVEN)

    def f32(u):
        return sf.Float32.from_bytes(struct.pack(">I", u))

    def bits(x):
        return struct.unpack(">I", x.to_bytes())[0]

    ops = {"add": sf.f32_add, "sub": sf.f32_sub, "mul": sf.f32_mul, "div": sf.f32_div,
           "sqrt": lambda a, b: sf.f32_sqrt(a)}
    files = sorted(glob.glob(os.path.join(argv[1], "*.txt")))
    checked = bad = 0
    for path in files:
        for lineno, line in enumerate(open(path), 1):
            if line.startswith("#") or not line.strip():
                continue
            fields = line.split()
            if len(fields) != 5 or fields[0] not in ops:
                print("%s:%d: malformed sample line (want: op a b result flags)" % (path, lineno))
                return 1
            a, b, r, fl = (int(x, 16) for x in fields[1:])
            sf.set_exception_flags(0)
            want = bits(ops[fields[0]](f32(a), f32(b)))
            # softfloatpy's flag bits are {invalid, infinite, overflow, underflow, inexact}
            # = 16, 8, 4, 2, 1: the bench's {nv, dz, of, uf, nx} order.
            want_flags = int(sf.get_exception_flags()) & 0x1F
            checked += 1
            if want != r or want_flags != fl:
                bad += 1
                if bad <= 10:
                    print("%s:%d: %s %08x %08x: softfloat %08x flags %02x, rtl %08x flags %02x"
                          % (path, lineno, fields[0], a, b, want, want_flags, r, fl))
    if checked == 0:
        print("softfloat_check: no samples in %s: skipped" % argv[1])
        return 77
    print("softfloat_check: %d results from %d files, %d mismatches" % (checked, len(files), bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
