#!/usr/bin/python3
"""Independent reader for the Seismic Unix (.su) and SAC binary seismograms that
su_sac_fixture writes: parses every header word with struct at the offsets of the published
layouts (SEG-Y rev 1 trace header with SU's segy.h words; the SAC manual's header table),
derives the expected values from manifest.json (geometry, sample interval, Ricker wavelets)
and checks the headers, the undefined words, the samples, the file sizes and the byte order.
Uses only numpy and struct; nothing of the project.
  read_su_sac.py FIXTURE_DIR
"""
import json
import math
import os
import struct
import sys

import numpy as np

# --- Seismic Unix: 240-byte trace header, byte offsets from 0 (segy.h gives them from 1) ---
SU_HEADER_BYTES = 240
SU_WORDS = {  # name: (offset, struct format)
    "tracl": (0, "i"), "tracr": (4, "i"), "fldr": (8, "i"), "tracf": (12, "i"),
    "trid": (28, "h"), "offset": (36, "i"), "gelev": (40, "i"), "selev": (44, "i"),
    "sdepth": (48, "i"), "scalel": (68, "h"), "scalco": (70, "h"), "sx": (72, "i"),
    "sy": (76, "i"), "gx": (80, "i"), "gy": (84, "i"), "counit": (88, "h"), "ns": (114, "H"),
    "dt": (116, "H"), "d1": (180, "f"), "f1": (184, "f"), "ntr": (204, "i"),
}

# --- SAC: 158 words, floats 0-69, integers/enumerated/logicals 70-109, then 192 characters ---
SAC_FLOATS = (
    ["delta", "depmin", "depmax", "scale", "odelta", "b", "e", "o", "a", "internal9"]
    + [f"t{i}" for i in range(10)] + ["f"] + [f"resp{i}" for i in range(10)]
    + ["stla", "stlo", "stel", "stdp", "evla", "evlo", "evel", "evdp", "mag"]
    + [f"user{i}" for i in range(10)]
    + ["dist", "az", "baz", "gcarc", "internal54", "internal55", "depmen", "cmpaz", "cmpinc",
       "xminimum", "xmaximum", "yminimum", "ymaximum"]
    + [f"unused{w}" for w in range(63, 70)])
SAC_INTS = (
    ["nzyear", "nzjday", "nzhour", "nzmin", "nzsec", "nzmsec", "nvhdr", "norid", "nevid", "npts",
     "internal80", "nwfid", "nxsize", "nysize", "unused84", "iftype", "idep", "iztype",
     "unused88", "iinst", "istreg", "ievreg", "ievtyp", "iqual", "isynth", "imagtyp", "imagsrc"]
    + [f"unused{w}" for w in range(97, 105)]
    + ["leven", "lpspol", "lovrok", "lcalda", "unused109"])
SAC_TEXT = (
    [("kstnm", 8), ("kevnm", 16), ("khole", 8), ("ko", 8), ("ka", 8)]
    + [(f"kt{i}", 8) for i in range(10)]
    + [("kf", 8), ("kuser0", 8), ("kuser1", 8), ("kuser2", 8), ("kcmpnm", 8), ("knetwk", 8),
       ("kdatrd", 8), ("kinst", 8)])
assert len(SAC_FLOATS) == 70 and len(SAC_INTS) == 40 and sum(n for _, n in SAC_TEXT) == 192
assert SAC_FLOATS.index("dist") == 50 and 70 + SAC_INTS.index("npts") == 79
SAC_HEADER_BYTES = 632
ITIME, IDISP, IVEL, IB = 1, 6, 7, 9

# The component conventions (x right, y up): SAC name, IDEP, CMPAZ, CMPINC.
COMPONENTS = {"vx": ("VX", IVEL, 90.0, 90.0), "vy": ("VY", IVEL, 0.0, 0.0),
              "ux": ("UX", IDISP, 90.0, 90.0), "uy": ("UY", IDISP, 0.0, 0.0)}


def ricker(f0, t0, t):
    q = (math.pi * f0 * (t - t0)) ** 2
    return (1.0 - 2.0 * q) * np.exp(-q)


def expected_samples(manifest, trace, t):
    return trace["amplitude"] * ricker(manifest["f0"], trace["t0"], t)


def check_samples(where, got, exact, resampled):
    """float32 rounding (and, after SU's cubic resampling, its O(dt^4) error) only."""
    peak = np.abs(exact).max()
    tolerance = (2e-7 * peak) if resampled else (2.0 ** -23 * np.abs(exact) + 1e-30)
    bad = np.abs(got - exact) > tolerance
    assert not bad.any(), (where, int(np.argmax(bad)), got[bad][:3], exact[bad][:3])
    return float(np.linalg.norm(got - exact) / np.linalg.norm(exact))


def nearest_integer(value):
    """Rounded half away from zero (the fixture avoids ties anyway)."""
    return int(math.copysign(math.floor(abs(value) + 0.5), value))


def mm(metres):
    return nearest_integer(metres * 1000.0)


def su_time_axis(dt, n):
    """The documented rule: whole microseconds (the largest <= dt), the same time span."""
    us = dt * 1e6
    if abs(us - round(us)) <= 1e-9 * round(us):
        return round(us), n, False
    interval = math.floor(us)
    return interval, math.floor((n - 1) * dt / (interval * 1e-6) + 1e-9) + 1, True


def check_su(path, entry, manifest):
    data = open(path, "rb").read()
    receivers = manifest["receivers"]
    sx, sy = manifest["source"]
    interval_us, ns, resampled = su_time_axis(entry["dt"], entry["n_samples"])
    trace_bytes = SU_HEADER_BYTES + 4 * ns
    assert len(data) == len(entry["traces"]) * trace_bytes, (path, len(data), trace_bytes)
    errors = []
    for k, trace in enumerate(entry["traces"]):
        start = k * trace_bytes
        header = data[start:start + SU_HEADER_BYTES]
        # Little-endian: read the other way round, tracl and ns would be nonsense.
        assert struct.unpack_from(">i", header, 0)[0] != k + 1, "big-endian trace header"
        words = {name: struct.unpack_from("<" + fmt, header, offset)[0]
                 for name, (offset, fmt) in SU_WORDS.items()}
        gx, gy = receivers[trace["receiver"]]["position"]
        expected = {
            "tracl": k + 1, "tracr": k + 1, "tracf": k + 1, "fldr": 1, "trid": 1,
            "offset": nearest_integer(gx - sx),  # whole metres, not scaled
            "gelev": mm(gy), "selev": mm(sy), "sdepth": mm(-sy), "scalel": -1000, "scalco": -1000,
            "sx": mm(sx), "sy": mm(sy), "gx": mm(gx), "gy": mm(gy), "counit": 1,
            "ns": ns, "dt": interval_us, "d1": float(np.float32(interval_us * 1e-6)), "f1": 0.0,
            "ntr": len(entry["traces"]),
        }
        for name, value in expected.items():
            assert words[name] == value, (path, k, name, words[name], value)
        # Every other header byte is zero.
        used = set()
        for offset, fmt in SU_WORDS.values():
            used.update(range(offset, offset + struct.calcsize(fmt)))
        stray = [b for b in range(SU_HEADER_BYTES) if b not in used and header[b] != 0]
        assert not stray, (path, k, "non-zero unset header bytes", stray[:8])
        samples = np.frombuffer(data, "<f4", ns, start + SU_HEADER_BYTES).astype(np.float64)
        t = np.arange(ns) * (interval_us * 1e-6)
        errors.append(check_samples(f"{path} trace {k}", samples,
                                    expected_samples(manifest, trace, t), resampled))
    return f"{len(entry['traces'])} traces x {ns} samples at {interval_us} us" + (
        f" (resampled from {entry['dt'] * 1e6:.6g} us; relative L2 error <= {max(errors):.2e})"
        if resampled else "")


def check_sac(path, entry, manifest):
    data = open(path, "rb").read()
    npts = entry["n_samples"]
    assert len(data) == SAC_HEADER_BYTES + 4 * npts, (path, len(data))
    # SAC readers tell the byte order by NVHDR (word 76): 6 one way, garbage the other.
    assert struct.unpack_from("<i", data, 4 * 76)[0] == 6, "NVHDR is not 6 little-endian"
    assert struct.unpack_from(">i", data, 4 * 76)[0] != 6
    floats = dict(zip(SAC_FLOATS, struct.unpack_from("<70f", data, 0)))
    ints = dict(zip(SAC_INTS, struct.unpack_from("<40i", data, 280)))
    text, at = {}, 440
    for name, size in SAC_TEXT:
        text[name] = data[at:at + size].decode("ascii")
        at += size

    (trace,) = entry["traces"]
    receiver = manifest["receivers"][trace["receiver"]]
    x, y = receiver["position"]
    sx, sy = manifest["source"]
    dt = entry["dt"]
    samples = np.frombuffer(data, "<f4", npts, SAC_HEADER_BYTES).astype(np.float64)
    name, idep, cmpaz, cmpinc = COMPONENTS[entry["component"]]
    want_floats = {
        "delta": dt, "b": 0.0, "e": (npts - 1) * dt, "depmin": samples.min(),
        "depmax": samples.max(), "cmpaz": cmpaz, "cmpinc": cmpinc, "stlo": x, "stla": y,
        "stel": y, "user0": x, "user1": y, "evlo": sx, "evla": sy, "evdp": -sy,
        "dist": math.hypot(x - sx, y - sy) / 1000.0,
    }
    want_ints = {
        "npts": npts, "nvhdr": 6, "iftype": ITIME, "leven": 1, "idep": idep, "iztype": IB,
        "nzyear": 1970, "nzjday": 1, "nzhour": 0, "nzmin": 0, "nzsec": 0, "nzmsec": 0,
        "lcalda": 0, "lpspol": 0, "lovrok": 1,
    }
    want_text = {"kstnm": receiver["name"][:8], "kcmpnm": name, "kuser0": "x_m", "kuser1": "y_m",
                 "kinst": manifest["method"]}
    for key, value in want_floats.items():
        assert np.isclose(floats[key], np.float32(value), rtol=2.0 ** -23, atol=0), \
            (path, key, floats[key], value)
    # The mean of a Ricker is nearly zero: compare against the peak, not itself.
    assert abs(floats["depmen"] - samples.mean()) <= 1e-9 * np.abs(samples).max(), \
        (path, floats["depmen"], samples.mean())
    for key, value in want_ints.items():
        assert ints[key] == value, (path, key, ints[key], value)
    for key, value in want_text.items():
        size = dict(SAC_TEXT)[key]
        assert text[key] == value.ljust(size), (path, key, text[key], value)
    # Everything else is undefined: -12345.0, -12345 and "-12345  " in every 8 characters.
    for key, value in floats.items():
        assert key in want_floats or key == "depmen" or value == -12345.0, (path, key, value)
    for key, value in ints.items():
        assert key in want_ints or value == -12345, (path, key, value)
    for key, size in SAC_TEXT:
        assert key in want_text or text[key] == "-12345  " * (size // 8), (path, key, text[key])
    check_samples(path, samples, expected_samples(manifest, trace, np.arange(npts) * dt), False)
    return f"npts {npts} at delta {floats['delta']:.6g} s, KSTNM '{text['kstnm'].rstrip()}'"


def main():
    directory = sys.argv[1]
    manifest = json.load(open(os.path.join(directory, "manifest.json")))
    listed = {e["file"] for e in manifest["files"]}
    present = set(os.listdir(directory))
    assert listed <= present, ("missing", listed - present)
    assert not any(f.endswith(".tmp") for f in present), "a temporary file was left behind"
    for entry in manifest["files"]:
        check = check_su if entry["format"] == "su" else check_sac
        report = check(os.path.join(directory, entry["file"]), entry, manifest)
        print(f"{entry['file']}: {report}")
    print(f"read {len(listed)} files in {directory}: headers, undefined words, samples, sizes "
          "and byte order as documented")


if __name__ == "__main__":
    main()
