#!/usr/bin/python3
"""Checks PNG files without the writer's code (zlib + struct, the PNG specification):
signature, IHDR size WIDTHxHEIGHT, 8-bit RGB(A), the image data decodes, and the picture is
not blank: at least 2 % of the pixels differ from the background (the most common colour)
and there are at least 3 distinct colours.
  check_png.py WIDTHxHEIGHT FILE.png [FILE.png ...] [--blue present|absent]
(WIDTHxHEIGHT = "any" skips the size). --blue: at least 0.5 % of the pixels are blue (blue
above red by more than 60 of 255: the negative half of the diverging snapshot scale), or none
is (a sequential white-yellow-red scale).
"""
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG (signature)"
    pos, chunks = 8, {}
    idat = b""
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == crc, f"{path}: bad CRC in {kind}"
        if kind == b"IDAT":
            idat += body
        chunks.setdefault(kind, body)
        pos += 12 + length
        if kind == b"IEND":
            break
    assert b"IEND" in chunks, f"{path}: truncated (no IEND)"
    w, h, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert depth == 8 and colour in (2, 6), f"{path}: expected 8-bit RGB or RGBA, found depth {depth} type {colour}"
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    assert len(raw) == h * (stride + 1), f"{path}: image data of {len(raw)} bytes for {w}x{h}"
    # Undo the per-row filters (PNG spec 9.2) to get the pixels.
    rows, prev = [], bytearray(stride)
    for r in range(h):
        f = raw[r * (stride + 1)]
        line = bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


args = sys.argv[1:]
blue = None
if "--blue" in args:
    k = args.index("--blue")
    blue = args[k + 1]
    assert blue in ("present", "absent"), f"--blue {blue}: use present or absent"
    del args[k:k + 2]
size = args[0]
for path in args[1:]:
    w, h, bpp, rows = read_png(path)
    if size != "any":
        ew, eh = (int(v) for v in size.split("x"))
        assert (w, h) == (ew, eh), f"{path}: {w}x{h} pixels, expected {ew}x{eh}"
    counts = {}
    for line in rows[::2]:
        for i in range(0, len(line), bpp * 2):
            px = line[i:i + 3]
            counts[px] = counts.get(px, 0) + 1
    total = sum(counts.values())
    background = max(counts.values())
    assert len(counts) >= 3, f"{path}: only {len(counts)} colours: blank"
    assert total - background >= 0.02 * total, f"{path}: {100 * (total - background) / total:.2f} % of the pixels differ from the background: nearly blank"
    bluish = sum(n for px, n in counts.items() if px[2] - px[0] > 60)
    if blue == "present":
        assert bluish >= 0.005 * total, f"{path}: {bluish} blue pixels of {total}, expected a diverging scale"
    if blue == "absent":
        assert bluish == 0, f"{path}: {bluish} blue pixels of {total}, expected none (a sequential scale)"
    print(f"{path}: {w}x{h}, {len(counts)} colours, {100 * (total - background) / total:.1f} % non-background"
          + ("" if blue is None else f", {100 * bluish / total:.2f} % blue"))
