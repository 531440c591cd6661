"""read_png: 8-bit RGB or RGBA PNG -> (h, w, channels) uint8 numpy array, with the standard
library's zlib (no imaging package needed). Enough for the files aer and Chromium write."""
import struct
import zlib

import numpy as np


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body[:13])
            assert depth == 8 and colour in (2, 6) and interlace == 0, f"{path}: unsupported PNG"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, width * channels + 1)
    out = np.zeros((height, width, channels), np.int32)
    zero = np.zeros((width, channels), np.int32)
    for y in range(height):
        kind = raw[y, 0]
        row = raw[y, 1:].astype(np.int32).reshape(width, channels)
        up = out[y - 1] if y > 0 else zero
        if kind == 0:
            out[y] = row
        elif kind == 1:  # sub: a running sum along the row
            out[y] = np.cumsum(row, axis=0) & 255
        elif kind == 2:
            out[y] = (row + up) & 255
        else:  # average, paeth: pixel by pixel, all channels at once
            cur = out[y]
            left = np.zeros(channels, np.int32)
            upper_left = np.zeros(channels, np.int32)
            for x in range(width):
                u = up[x]
                if kind == 3:
                    pred = (left + u) // 2
                else:
                    p = left + u - upper_left
                    pa, pb, pc = np.abs(p - left), np.abs(p - u), np.abs(p - upper_left)
                    pred = np.where((pa <= pb) & (pa <= pc), left, np.where(pb <= pc, u, upper_left))
                cur[x] = (row[x] + pred) & 255
                left, upper_left = cur[x], u
    return out.astype(np.uint8)
