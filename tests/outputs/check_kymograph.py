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


# The plot's viewport (plot.c: plvpor(0.1, 0.82, 0.1, 0.9)): the image between its frame lines.
x_mid = int(0.46 * w)
col = [px[y][x_mid] for y in range(h)]
frame = [y for y in range(h) if dark(col[y])]
top, bottom = frame[0], frame[-1]
assert bottom - top > h // 2, "no plot frame found at x = %d" % x_mid
# The colour bar: the right-most frame to the right of the viewport, found on the middle row.
row = px[(top + bottom) // 2]
xs = [x for x in range(int(0.83 * w), w) if dark(row[x])]
assert len(xs) >= 2, "no colour bar frame found"
bl, br = xs[0], next(x for x in xs[1:] if x > xs[0] + 3)
bx = (bl + br) // 2
# its frame lines above and below the middle row (tick marks inside the bar are lighter)
def line(c):
    return max(c) < 160 and max(c) - min(c) < 16


ymid = (top + bottom) // 2
btop = next(y for y in range(ymid, 0, -1) if line(px[y][bx]))
bbot = next(y for y in range(ymid, h) if line(px[y][bx]))
assert bbot - btop > 100, "colour bar frame too short (%d..%d)" % (btop, bbot)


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
