#!/usr/bin/env python3
"""check_kymograph.py KYMO_KNOWN DIR: renders the kymograph of known curvatures (kymo_known:
the rig's joints at kappa = -100, 0, -50 1/m, base to tip) and reads the PNG back: each joint's
band must have the colour bar's colour at that kappa, the bar spanning -100..+100 between its
frame lines. Painting the data's min..max over the bar (the old bug) puts kappa = 0 at the
bar's top colour and fails here."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pngread  # noqa: E402

exe, out = sys.argv[1], sys.argv[2]
os.makedirs(out, exist_ok=True)
subprocess.run([exe, out], check=True)
w, h, px = pngread.read(os.path.join(out, "kymograph.png"))


def dark(c):
    """A frame line's pixel: grey (antialiased black), not a colour of the map."""
    return max(c) < 200 and max(c) - min(c) < 16


def dist(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


# The plot's viewport (plot.c: plvpor(0.1, 0.74, 0.1, 0.9)): the image between its frame lines.
x_mid = int(0.44 * w)
top = next(y for y in range(h // 2, 0, -1) if dark(px[y][x_mid]))
bottom = next(y for y in range(h // 2, h) if dark(px[y][x_mid]))
assert bottom - top > h // 2, "no plot frame found at x = %d (%d..%d)" % (x_mid, top, bottom)
# The colour bar: the first frame line to the right of the viewport, on the middle row.
row = px[(top + bottom) // 2]
right = next(x for x in range(x_mid, w) if dark(row[x]))  # the viewport's right frame
xs = [x for x in range(right + 5, w) if dark(row[x])]
assert len(xs) >= 2, "no colour bar frame found"
bl = xs[0]
br = next(x for x in xs[1:] if x > bl + 3)
bx = (bl + br) // 2
# its ends: red (the +max end) at the top, blue (-max) at the bottom, inside the frame lines
reds = [y for y in range(h) if px[y][bx][0] - px[y][bx][2] > 40]
blues = [y for y in range(h) if px[y][bx][2] - px[y][bx][0] > 40]
btop, bbot = min(reds) - 1, max(blues) + 1
print("plot frame y %d..%d; colour bar x %d..%d, y %d..%d" % (top, bottom, bl, br, btop, bbot))
assert bbot - btop > 100, "colour bar too short (%d..%d)" % (btop, bbot)


def bar_colour(kappa, kmax=100.0):
    """The bar's colour at kappa: -kmax at its bottom frame, +kmax at its top."""
    f = (kappa + kmax) / (2 * kmax)
    y = int(round(bbot - f * (bbot - btop)))
    # the mean of the rows 5 pixels above and below: the gradient is linear there, and a tick
    # mark drawn across the bar at this value does not count
    y = min(max(y, btop + 7), bbot - 7)  # inside the frame lines
    a, b = px[y - 5][bx], px[y + 5][bx]
    return tuple((u + v) // 2 for u, v in zip(a, b))


# The three joints' bands, equal heights between the frame lines, base (joint 0) at the bottom.
fails = 0
for j, kappa in enumerate((-100.0, 0.0, -50.0)):
    y = int(bottom - (j + 0.5) * (bottom - top) / 3)
    got, want = px[y][x_mid], bar_colour(kappa)
    ok = dist(got, want) <= 10
    print("joint %d: kappa %+5.0f 1/m: image %s, colour bar %s: %s"
          % (j, kappa, got, want, "ok" if ok else "MISMATCH"))
    fails += not ok
# kappa = 0 is the bar's middle (white in the diverging map), not its top
zero = px[int(bottom - 1.5 * (bottom - top) / 3)][x_mid]
if dist(zero, bar_colour(100.0)) <= 10:
    print("kappa = 0 painted in the bar's colour at +100: colours stretched over min..max")
    fails += 1
sys.exit(1 if fails else 0)
