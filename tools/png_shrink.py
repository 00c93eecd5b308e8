#!/usr/bin/env python3
"""png_shrink.py FILE.png...: rewrite the plots' PNGs (8-bit RGB or RGBA, not
interlaced) as 8-bit palette PNGs, each channel rounded to 6 levels (216 colours) after
compositing on white, compressed at zlib level 9. Only the Python standard library (no
ImageMagick on the build machine); used by tools/figures.sh to keep docs/figures small."""
import struct
import sys
import zlib


def chunks(data):
    pos = 8
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        yield kind, data[pos + 8:pos + 8 + n]
        pos += 12 + n


def unfilter(raw, width, height, bpp):
    stride = width * bpp
    out = bytearray(height * stride)
    prev = bytearray(stride)
    pos = 0
    for y in range(height):
        ftype = raw[pos]
        line = bytearray(raw[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        if ftype == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif ftype == 2:
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 255
        elif ftype == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif ftype == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 255
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return out


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def shrink(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return
    idat = b""
    for kind, body in chunks(data):
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
    if depth != 8 or interlace or ctype not in (2, 6):
        return  # already a palette image, or a format this does not handle
    bpp = 3 if ctype == 2 else 4
    px = unfilter(zlib.decompress(idat), width, height, bpp)
    level = [min(5, (v * 5 + 127) // 255) for v in range(256)]
    rows = bytearray()
    for y in range(height):
        rows.append(0)
        base = y * width * bpp
        for x in range(width):
            i = base + x * bpp
            r, g, b = px[i], px[i + 1], px[i + 2]
            if bpp == 4:  # composite on white
                a = px[i + 3]
                r = (r * a + 255 * (255 - a)) // 255
                g = (g * a + 255 * (255 - a)) // 255
                b = (b * a + 255 * (255 - a)) // 255
            rows.append(36 * level[r] + 6 * level[g] + level[b])
    palette = bytes(c * 51 for r in range(6) for g in range(6) for b in range(6) for c in (r, g, b))
    out = b"\x89PNG\r\n\x1a\n"
    out += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 3, 0, 0, 0))
    out += chunk(b"PLTE", palette)
    out += chunk(b"IDAT", zlib.compress(bytes(rows), 9))
    out += chunk(b"IEND", b"")
    if len(out) < len(data):
        open(path, "wb").write(out)


for p in sys.argv[1:]:
    shrink(p)
