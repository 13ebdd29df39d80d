"""PNG reading and writing with zlib and numpy only (8-bit greyscale, RGB or RGBA, not
interlaced: what arbormesh and Chromium write), for the report tests."""
import struct
import zlib

import numpy as np


def read_png(path):
    """The image as a (height, width, channels) uint8 array."""
    data = open(path, 'rb').read()
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('%s: not a PNG file' % path)
    at, idat, header = 8, [], None
    while at < len(data):
        length, kind = struct.unpack('>I4s', data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if zlib.crc32(data[at + 4:at + 8 + length]) != struct.unpack('>I', data[at + 8 + length:at + 12 + length])[0]:
            raise ValueError('%s: bad CRC in chunk %s' % (path, kind))
        if kind == b'IHDR':
            header = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat.append(body)
        at += 12 + length
    width, height, depth, colour, _, _, interlace = header
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    if depth != 8 or interlace:
        raise ValueError('%s: only 8-bit, non-interlaced PNGs are read here' % path)
    raw = np.frombuffer(zlib.decompress(b''.join(idat)), dtype=np.uint8).reshape(height, 1 + width * channels)
    kinds = raw[:, 0].astype(np.int32)
    raw = raw[:, 1:].reshape(height, width, channels).astype(np.int32)
    # Pixel (y, x) depends on its left, upper and upper-left neighbours only: decode along
    # anti-diagonals y + x = s, all rows at once (width + height steps, not width x height).
    out = np.zeros((height + 1, width + 1, channels), dtype=np.int32)  # a zero row and column before
    for s in range(width + height - 1):
        ys = np.arange(max(0, s - width + 1), min(height, s + 1))
        xs = s - ys
        a, b, c = out[ys + 1, xs], out[ys, xs + 1], out[ys, xs]
        k = kinds[ys][:, None]
        p = a + b - c
        pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
        paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
        pred = np.select([k == 0, k == 1, k == 2, k == 3], [0, a, b, (a + b) // 2], paeth)
        out[ys + 1, xs + 1] = (raw[ys, xs] + pred) & 255
    return out[1:, 1:].astype(np.uint8)


def write_png(path, image):
    """Writes a (height, width, 3) uint8 array (for looking at a crop of a screenshot)."""
    h, w, _ = image.shape
    raw = b''.join(b'\x00' + image[y].tobytes() for y in range(h))

    def chunk(kind, body):
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body))
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
                chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
