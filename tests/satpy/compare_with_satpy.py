#!/usr/bin/python3
"""limbus's readers against satpy's on the real files of tests/data/realdata.

satpy (pytroll, Debian's python3-satpy 0.39) is the reader most users of
these products run, and independent of limbus. For each file set, on a grid
of pixels: the pixel values must be equal (limbus turns JMA's infrared counts
round, 1023 - count, so that the disk is bright), and the geodetic longitude
and latitude must agree within 1e-6 deg, on the same pixel, except where
docs/formats.md documents a decided difference (JMA HRIT lines, below).

And Himawari Standard Data: segments 9 and 10 of an infrared disk that the
tests write from JMA's guide (limbus_write_hsd_files), read by satpy's ahi_hsd.

Usage: compare_with_satpy.py DUMP_EXE DATA_DIR WORK_DIR WRITE_HSD_EXE
Exit 0: all agree; 1: a difference (printed); 77: satpy is not installed.
"""
import json
import os
import subprocess
import sys
import warnings

try:
    import numpy as np
    from satpy import Scene
except ImportError as e:  # the test is skipped, not passed
    print("satpy is not installed (%s): skipped" % e)
    sys.exit(77)

warnings.filterwarnings("ignore")
TOLERANCE_DEG = 1e-6
STEP = 37  # every 37th column and line: about 10^4 pixels of a 3712-column segment pair

# limbus_line_shift: satpy's row that has the geolocation of limbus's row r is
# r + shift. JMA HRIT: the CGMS Global Specification (4.4.4) defines the line
# as LOFF + nint(y 2^-16 LFAC) exactly as the column is COFF + nint(x 2^-16
# CFAC), both counted from 1 at the first line and column, and JMA's record
# 128 gives the segment's first line in those numbers; limbus applies that to
# both axes. satpy 0.39's hrit_jma applies it to columns but counts the
# segment's lines from the south (loff - (segments - segment - 1) lines),
# which puts the equator on line 1376 where the columns' centre is 1375: one
# line south of the specification's. docs/formats.md, "Himawari HRIT lines".
def seviri(name, satellite, channel, segments, slot, grid_shift=None):
    """A SEVIRI HRIT case: the channel's segments of one slot, with its prologue and epilogue."""
    prefix = "H-000-%s__-%s________-" % (satellite, satellite)
    files = [prefix + "%s-%06d___-%s-__" % (channel.ljust(9, "_"), k, slot) for k in segments]
    files += [prefix + "_________-%s______-%s-__" % (kind, slot) for kind in ("PRO", "EPI")]
    case = {"name": name, "reader": "seviri_l1b_hrit", "dataset": channel, "files": files,
            "value": lambda counts: counts, "limbus_line_shift": 0}
    if grid_shift:
        case["satpy_grid_shift_m"] = grid_shift
    return case


CASES = [
    {"name": "Himawari-8 B11 segment 10 (JMA HRIT, bzip2)", "reader": "ahi_hrit", "dataset": "B11",
     "files": ["IMG_DK01B11_202009201110_010.hrit.bz2"],
     # satpy finds JMA HRIT files by their JMA names (no .hrit before .bz2).
     "satpy_names": {"IMG_DK01B11_202009201110_010.hrit.bz2": "IMG_DK01B11_202009201110_010.bz2"},
     "value": lambda counts: 1023 - counts, "limbus_line_shift": 1},
    # Processed before December 2017 (TypeOfEarthModel 1): the image lies
    # half a pixel north and west of the nominal grid. EUMETSAT's notice of
    # the correction gives that as "1.5 km North and 1.5 km West" observed
    # against coastlines; satpy moves the grid by exactly 1500 m, limbus by
    # half a pixel (1500.2 m): the two differ by 0.2 m at the sub-satellite
    # point, which the notice's 0.1 km does not decide. satpy's grid is moved
    # by that 0.2 m before comparing. docs/formats.md, "SEVIRI before 2017".
    seviri("Meteosat-9 IR_108 segments 4+5 (EUMETSAT HRIT)", "MSG2", "IR_108", (4, 5), "201010111400",
           lambda pixel_m: pixel_m / 2.0 - 1500.0),
] + [
    seviri("Meteosat-11 VIS006 segment 4 at %s (EUMETSAT HRIT)" % t, "MSG4", "VIS006", (4,), "20210526" + t)
    for t in ("0000", "0600")
] + [
    # HRV: the lower window, whose columns record 2's COFF places (the 2010
    # slot's window starts at column 1413 from the east, the 2021 one's at 1);
    # the 2010 grid moved by 1.5 km as the other channels, 1.5 HRV pixels.
    seviri("Meteosat-9 HRV segments 12+13 (EUMETSAT HRIT, 2010)", "MSG2", "HRV", (12, 13), "201010111400",
           lambda pixel_m: 1.5 * pixel_m - 1500.0),
    seviri("Meteosat-11 HRV segment 12 at 0600 (EUMETSAT HRIT, 2021)", "MSG4", "HRV", (12,), "202105260600"),
]

# Himawari Standard Data written from the guide: limbus turns the counts
# round, (2^12 - 1) - count, where block 5's gain is negative (infrared), and
# makes the error and outside-scan counts 0. Lines from block 7's first line,
# as for JMA HRIT; here satpy puts them on the same lines (its ahi_hsd line
# offset is LOFF - 1 - segment_index x lines, 0-based: the same numbering).
CASES.append({"name": "Himawari-8 B11 segments 9+10 (Himawari Standard Data written from JMA's guide)",
              "reader": "ahi_hsd", "dataset": "B11", "write_hsd": (9, 10),
              "files": ["HS_H08_20200920_1110_B11_FLDK_R20_S%02d10.DAT" % k for k in (9, 10)],
              "value": lambda counts: 4095 - counts if counts < 4096 else 0, "limbus_line_shift": 0})


def satpy_dataset(case, data_dir, work):
    """satpy's counts and lon/lat of the case's segments (not padded to the full disk)."""
    paths = []
    for f in case["files"]:
        name = case.get("satpy_names", {}).get(f, f)
        link = os.path.join(work, name)
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(data_dir, f)), link)
        paths.append(link)
    kwargs = {"fill_hrv": False} if case["dataset"] == "HRV" else {}  # the window, not padded to 11136 columns
    scn = Scene(filenames=paths, reader=case["reader"], reader_kwargs=kwargs)
    scn.load([case["dataset"]], calibration="counts", pad_data=False)
    d = scn[case["dataset"]]
    area = d.attrs["area"]
    lons, lats = area.get_lonlats()
    if "satpy_grid_shift_m" not in case:
        return np.asarray(d.values, dtype=float), lons, lats, None
    # The grid's coordinates east and south by the shift (the image moves north and west on it).
    shift = case["satpy_grid_shift_m"](abs(area.pixel_size_x))
    llx, lly, urx, ury = area.area_extent
    moved = area.copy(area_extent=(llx + shift, lly - shift, urx + shift, ury - shift))
    moved_lons, moved_lats = moved.get_lonlats()
    return np.asarray(d.values, dtype=float), moved_lons, moved_lats, (lons, lats)


def compare(case, dump_exe, data_dir, work):
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, "limbus.json")
    segments = [os.path.join(data_dir, f) for f in case["files"]]
    subprocess.run([dump_exe, str(STEP), out] + segments, check=True)
    with open(out) as f:
        limbus = json.load(f)
    counts, lons, lats, unmoved = satpy_dataset(case, data_dir, work)
    if counts.shape != (limbus["height"], limbus["width"]):
        return report(case, ["satpy's image is %s, limbus's %d x %d" % (counts.shape, limbus["height"], limbus["width"])])
    problems, values, positions = [], 0, 0
    shift = case["limbus_line_shift"]
    same_row_miss = []
    for p in limbus["pixels"]:
        r, c = p["line"], p["column"]
        if np.isfinite(counts[r, c]):
            values += 1
            expected = case["value"](counts[r, c])
            if p["value"] != expected:
                problems.append("pixel (%d, %d): limbus %g, satpy %g" % (c, p["line"], p["value"], expected))
        if p["lat"] is None or r + shift >= lats.shape[0] or not np.isfinite(lats[r + shift, c]):
            continue
        positions += 1
        dlat = abs(p["lat"] - lats[r + shift, c])
        dlon = abs((p["lon"] - lons[r + shift, c] + 180.0) % 360.0 - 180.0)
        if max(dlat, dlon) > TOLERANCE_DEG:
            problems.append("pixel (%d, %d): limbus %.7f, %.7f; satpy (row +%d) %.7f, %.7f deg"
                            % (c, p["line"], p["lon"], p["lat"], shift, lons[r + shift, c], lats[r + shift, c]))
        if shift and np.isfinite(lats[r, c]):
            same_row_miss.append(abs(p["lat"] - lats[r, c]))
        if unmoved is not None:
            same_row_miss.append(abs(p["lat"] - unmoved[1][r, c]))
    if values < 100 or positions < 100:
        problems.append("too few pixels compared: %d values, %d positions" % (values, positions))
    # The documented difference must be there: one line (0.03 deg and more) or the 0.2 m grid shift (over 1e-6 deg
    # at the limb, where a scan angle moves the ground most).
    if shift and (not same_row_miss or min(same_row_miss) < 1e-3):
        problems.append("the documented one-line difference is not there (same-row latitude difference %g deg)"
                        % (min(same_row_miss) if same_row_miss else float("nan")))
    if unmoved is not None and (not same_row_miss or max(same_row_miss) <= TOLERANCE_DEG):
        problems.append("the documented 0.2 m grid difference is not there (largest latitude difference %g deg)"
                        % (max(same_row_miss) if same_row_miss else float("nan")))
    note = " (satpy one line south, as documented)" if shift else ""
    if unmoved is not None:
        note = " (satpy's grid moved by the documented 0.2 m; unmoved, latitudes up to %.1e deg apart)" % max(same_row_miss)
    return report(case, problems, "%d pixel values and %d positions compared%s" % (values, positions, note))


def report(case, problems, what="compared"):
    print("%s: %s: %s" % (case["name"], what, "agree" if not problems else "%d differ" % len(problems)))
    for p in problems[:10]:
        print("  " + p)
    return not problems


def main():
    dump_exe, data_dir, work, write_hsd_exe = sys.argv[1:5]
    ok = True
    for k, case in enumerate(CASES):
        case_dir = data_dir
        if "write_hsd" in case:  # files the tests write: into the case's own folder
            case_dir = os.path.join(work, "case%d" % k, "files")
            os.makedirs(case_dir, exist_ok=True)
            subprocess.run([write_hsd_exe, case_dir] + [str(n) for n in case["write_hsd"]], check=True)
        ok &= compare(case, dump_exe, case_dir, os.path.join(work, "case%d" % k))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
