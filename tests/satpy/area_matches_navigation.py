#!/usr/bin/python3
"""limbus's navigation out (issue 42) against pyresample and PROJ.

The area a navigation is written as (`limbus meta --area`, `limbus disk
--area`) is read by pyresample (Debian's python3-pyresample, independent of
limbus), its get_lonlats() compared on a grid of pixels with limbus's own
geolocation of the same sidecar (limbus_dump_navigation), the difference
taken in pixels through PROJ (pyproj) in the area's projection:
- a file's own navigation, and a pitch (a turn about the sweep-y imager's
  outer axis, exactly a shift of the grid), agree within 1e-3 px;
- a roll or a yaw is not a shift of the grid: the area's description states
  the fit's residual, and the measured difference must be that residual
  (RMS within 10 %: the fit samples another grid of pixels).
Then `limbus disk --corrected-meta` on the masked Meteosat-9 pair carries
the report's estimated corrections, and the INR image shift agrees with the
fitted grid's COFF/LOFF shift. Last, a GeoTIFF satpy 0.39 writes (through
rasterio) is read by limbus with satpy's area, within 1e-3 px.

Usage: area_matches_navigation.py LIMBUS DUMP_EXE DATA_DIR WORK_DIR
Exit 0: all agree; 1: a difference (printed); 77: pyresample is not installed.
"""
import glob
import json
import math
import os
import re
import subprocess
import sys

try:
    import numpy as np
    import pyproj
    import yaml
    from pyresample import area_config
except ImportError as e:  # the test is skipped, not passed
    print("pyresample is not installed (%s): skipped" % e)
    sys.exit(77)

LIMBUS, DUMP, DATA, WORK = (os.path.abspath(a) for a in sys.argv[1:5])
os.makedirs(WORK, exist_ok=True)
os.chdir(WORK)
STEP = 37
failures = []


def run(*args):
    subprocess.run([str(a) for a in args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def measured_px(sidecar, area_yaml):
    """RMS and max distance, px, between limbus's and pyresample's lon/lat of each pixel."""
    run(DUMP, STEP, "nav.json", sidecar)
    nav = json.load(open("nav.json"))
    name = next(iter(yaml.safe_load(open(area_yaml))))
    area = area_config.load_area(area_yaml, name)
    lons, lats = area.get_lonlats()
    proj = pyproj.Proj(area.crs)
    errs = []
    for p in nav["pixels"]:
        if p["lon"] is None:
            continue
        lon, lat = lons[p["line"], p["column"]], lats[p["line"], p["column"]]
        x1, y1 = proj(p["lon"], p["lat"])
        x2, y2 = proj(lon, lat)
        errs.append(math.hypot((x1 - x2) / area.pixel_size_x, (y1 - y2) / area.pixel_size_y))
    errs = np.array(errs)
    return len(errs), float(np.sqrt(np.mean(errs ** 2))), float(errs.max())


def stated_px(area_yaml):
    text = open(area_yaml).read()
    m = re.search(r"([0-9.]+) px RMS, ([0-9.]+) px at most", text)
    return float(m.group(1)), float(m.group(2))


def check(label, sidecar, area_yaml, exact):
    n, rms, worst = measured_px(sidecar, area_yaml)
    s_rms, s_max = stated_px(area_yaml)
    print("%s: %d pixels, pyresample vs limbus %.2e px RMS, %.2e px max; stated %.4f, %.4f"
          % (label, n, rms, worst, s_rms, s_max))
    if n < 100:
        failures.append("%s: only %d pixels on the Earth" % (label, n))
    if exact and (worst > 1e-3 or s_max > 1e-3):
        failures.append("%s: a shift of the grid, yet %.2e px apart (stated %.4f)" % (label, worst, s_max))
    if not exact and not (s_rms > 1e-3 and abs(rms - s_rms) <= 0.1 * s_rms):
        failures.append("%s: %.4f px RMS measured, %.4f stated" % (label, rms, s_rms))


def with_attitude(sidecar, out, **arcsec):
    d = json.load(open(sidecar))
    att = {"pitch_arcsec": 0.0, "roll_arcsec": 0.0, "yaw_arcsec": 0.0}
    att.update(arcsec)
    d["satellite"]["attitude"] = att
    json.dump(d, open(out, "w"))
    return out


msg = sorted(glob.glob(os.path.join(DATA, "H-000-MSG2__-MSG2________-*-201010111400-__")))
msg = [f for f in msg if "IR_108" in f or "PRO" in f or "EPI" in f]  # segments 4 and 5, prologue, epilogue
b11 = [os.path.join(DATA, "IMG_DK01B11_202009201110_010.hrit.bz2")]
for label, files in (("Meteosat-9 IR_108 4+5", msg), ("Himawari-8 B11", b11)):
    run(LIMBUS, "meta", *files, "--out", "nominal.json", "--area", "nominal.yaml")
    check(label + ", its own navigation", "nominal.json", "nominal.yaml", True)
    for axis, exact in (("pitch_arcsec", True), ("roll_arcsec", False), ("yaw_arcsec", False)):
        side = with_attitude("nominal.json", "moved.json", **{axis: 30.0})
        run(LIMBUS, "meta", side, "--area", "moved.yaml")
        check("%s, %s 30" % (label, axis), side, "moved.yaml", exact)

# The masked pair: the landmarks estimate pitch, roll and yaw.
run(LIMBUS, "meta", *msg, "--out", "nominal.json", "--area", "nominal.yaml")
run(LIMBUS, "disk", *msg, "--report", "disk.json", "--corrected-meta", "corrected.json", "--area", "corrected.yaml")
report, corrected = json.load(open("disk.json")), json.load(open("corrected.json"))
for k in ("pitch_arcsec", "roll_arcsec", "yaw_arcsec"):
    want = report["corrections"][k] if report["status"][k] == "estimated" else 0.0
    if abs(corrected["satellite"]["attitude"][k] - want) > 1e-9:
        failures.append("corrected sidecar %s %r, the report's %r" % (k, corrected["satellite"]["attitude"][k], want))
check("Meteosat-9 IR_108 4+5, corrected by limbus disk", "corrected.json", "corrected.yaml", False)

# limbus landmarks writes the same outputs from the coasts alone (the HRV window, no limb).
hrv = sorted(glob.glob(os.path.join(DATA, "H-000-MSG2__-MSG2________-*-201010111400-__")))
hrv = [f for f in hrv if "HRV" in f or "PRO" in f or "EPI" in f]
run(LIMBUS, "landmarks", *hrv, "--report", "hrv.json", "--corrected-meta", "hrv_nav.json", "--area", "hrv.yaml")
solution, hrv_nav = json.load(open("hrv.json"))["landmarks"]["solution"], json.load(open("hrv_nav.json"))
for k in ("pitch_arcsec", "roll_arcsec", "yaw_arcsec"):
    want = solution[k]["value"] if solution[k]["status"] == "estimated" else 0.0
    if abs(hrv_nav["satellite"]["attitude"][k] - want) > 1e-9:
        failures.append("limbus landmarks' sidecar %s %r, its solution's %r" % (k, hrv_nav["satellite"]["attitude"][k],
                                                                              want))
check("Meteosat-9 HRV 12+13, corrected by limbus landmarks", "hrv_nav.json", "hrv.yaml", False)

# The INR image shift is where the grid moves: the grid fitted to the
# corrected navigation without its yaw, against the file's own grid.
att = corrected["satellite"]["attitude"]
run(LIMBUS, "meta", with_attitude("corrected.json", "no_yaw.json", pitch_arcsec=att["pitch_arcsec"],
                                  roll_arcsec=att["roll_arcsec"]), "--area", "no_yaw.yaml")


def extent(area_yaml):
    a = next(iter(yaml.safe_load(open(area_yaml)).values()))
    e, shape = a["area_extent"], a["shape"]
    return e["lower_left_xy"] + e["upper_right_xy"], shape["width"], shape["height"]


(x0, y0, x1, y1), w, h = extent("nominal.yaml")
(u0, _, _, v1), _, _ = extent("no_yaw.yaml")
grid_shift = (-(u0 - x0) / ((x1 - x0) / w), (v1 - y1) / ((y1 - y0) / h))
inr = report["inr"]["image_shift_px"]
allowed = stated_px("no_yaw.yaml")[1]
print("INR image shift %s px, the fitted grid's %s px (its residual %.4f px)" % (inr, grid_shift, allowed))
if max(abs(inr[0] - grid_shift[0]), abs(inr[1] - grid_shift[1])) > allowed:
    failures.append("INR image shift %s px, the fitted grid moved %s px" % (inr, grid_shift))

# A GeoTIFF satpy writes (its geotiff writer, through rasterio) navigates
# itself in limbus: limbus's geolocation of it against satpy's own area.
import warnings
warnings.filterwarnings("ignore")
from satpy import Scene
scn = Scene(reader="seviri_l1b_hrit", filenames=msg)
scn.load(["IR_108"], calibration="counts")
scn.save_dataset("IR_108", filename="satpy.tif", writer="geotiff", dtype=np.uint16, enhance=False)
run(DUMP, STEP, "satpy_nav.json", "satpy.tif")
nav = json.load(open("satpy_nav.json"))
area = scn["IR_108"].attrs["area"]
lons, lats = area.get_lonlats()
proj = pyproj.Proj(area.crs)
worst, n = 0.0, 0
for p in nav["pixels"]:
    if p["lon"] is None or not np.isfinite(lons[p["line"], p["column"]]):
        continue
    x1, y1 = proj(p["lon"], p["lat"])
    x2, y2 = proj(lons[p["line"], p["column"]], lats[p["line"], p["column"]])
    worst = max(worst, math.hypot((x1 - x2) / area.pixel_size_x, (y1 - y2) / area.pixel_size_y))
    n += 1
print("satpy's GeoTIFF read by limbus: %d pixels, %.2e px from satpy's area at most (format %s)"
      % (n, worst, nav["format"]))
if n < 1000 or worst > 1e-3 or nav["format"] != "GeoTIFF (geos)":
    failures.append("satpy's GeoTIFF: %d pixels, %.2e px apart, read as %s" % (n, worst, nav["format"]))

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
