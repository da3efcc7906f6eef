"""load_outline: the default wheel's own outline, and one small bad file per rule (exact row, column, rule)."""

from pathlib import Path

import numpy as np
import pytest

import workbench as wb
from workbench.io import load_outline
from workbench.wheelfe import WheelGeometry
from workbench.wheelfe.polygon import wheel_outline

BAD = Path(__file__).resolve().parents[1] / "data" / "bad"


def write_outline(path, points_m, unit="mm", close=True, comment="default WheelGeometry outline"):
    scale = {"mm": 1e3, "m": 1.0}[unit]
    pts = np.vstack([points_m, points_m[:1]]) if close else np.asarray(points_m)
    with open(path, "w") as fh:
        fh.write(f"# {comment}\nr [{unit}],z [{unit}]\n")
        for r, z in pts * scale:
            fh.write(f"{r:.9f},{z:.9f}\n")
    return path


def test_default_wheel_outline_in_mm(tmp_path):
    pts = wheel_outline(WheelGeometry())
    path = write_outline(tmp_path / "outline.csv", pts)
    ds = load_outline(path)
    assert ds.sizes["point"] == len(pts)  # the closing repeat is dropped
    assert np.allclose(ds.r.values, pts[:, 0], atol=1e-12) and np.allclose(ds.z.values, pts[:, 1], atol=1e-12)
    assert ds.r.attrs["units"] == "m" and ds.z.attrs["units"] == "m" and ds.r.attrs["unit_in_file"] == "mm"
    assert list(ds.row.values) == list(range(3, 3 + len(pts)))  # comment line 1, header line 2
    assert ds.attrs["source"] == str(path) and len(ds.attrs["sha256"]) == 64
    assert ds.attrs["closed_by_repeat"] == 1 and ds.attrs["comment"] == "default WheelGeometry outline"
    # area of the section: the same as the mapped mesh's
    from workbench.wheelfe import wheel_mesh

    assert ds.attrs["area"] == pytest.approx(wheel_mesh().area_integral(lambda r, z: np.ones_like(r)), rel=1e-9)
    # the same outline in metres, open and clockwise, is the same polygon
    other = load_outline(write_outline(tmp_path / "outline_m.csv", pts[::-1], unit="m", close=False))
    assert other.attrs["closed_by_repeat"] == 0 and other.attrs["area"] == pytest.approx(-ds.attrs["area"])
    assert np.allclose(other.r.values[::-1], ds.r.values, atol=1e-12)
    assert wb.load_outline is load_outline


# file, row (as numbered in the file), column, words of the rule
CASES = [
    ("outline_missing_column.csv", 1, "z", "required column 'z' is missing"),
    ("outline_unknown_unit.csv", 1, "r [inch]", "unknown unit for a length"),
    ("outline_no_unit.csv", 1, "r", "needs its unit in the header"),
    ("outline_not_a_number.csv", 3, "z [mm]", "not a number"),
    ("outline_r_not_positive.csv", 5, "r [mm]", "r must be > 0 m"),
    ("outline_too_few_points.csv", 4, None, "at least 4 distinct points, got 3"),
    ("outline_repeated_point.csv", 4, None, "repeats the previous point (row 3): no two consecutive identical"),
    (
        "outline_self_intersecting.csv",
        2,
        None,
        "not simple: the edge from row 2 to row 3 crosses the edge from row 4 to row 5",
    ),
    ("outline_zero_area.csv", 2, None, "zero area"),
]


@pytest.mark.parametrize("name, row, column, rule", CASES, ids=[c[0] for c in CASES])
def test_bad_outline_reports_row_column_rule(name, row, column, rule):
    with pytest.raises(wb.DataError) as info:
        load_outline(BAD / name)
    problems = info.value.problems
    assert len(problems) == 1, problems
    p = problems[0]
    assert (p.file, p.row, p.column) == (str(BAD / name), row, column)
    assert rule in p.rule, p.rule
    assert f"row {row}" in str(info.value)


def test_all_cell_problems_at_once(tmp_path):
    path = tmp_path / "many.csv"
    path.write_text("r [mm],z [mm]\n100,0\nx,0\n200,100\n-1,y\n")
    with pytest.raises(wb.DataError) as info:
        load_outline(path)
    got = [(p.row, p.column, p.rule.split(" (")[0]) for p in info.value.problems]
    assert got == [
        (3, "r [mm]", "not a number"),
        (5, "r [mm]", "r must be > 0 m and <= 1 m"),
        (5, "z [mm]", "not a number"),
    ]


def test_all_polygon_problems_at_once(tmp_path):
    path = tmp_path / "dups.csv"
    path.write_text("r [mm],z [mm]\n100,0\n100,0\n200,0\n200,0\n200,100\n100,100\n")
    with pytest.raises(wb.DataError) as info:
        load_outline(path)
    assert [p.row for p in info.value.problems] == [3, 5]


def test_touching_edges_are_not_simple(tmp_path):
    # a vertex lying on a non-adjacent edge (the polygon touches itself)
    path = tmp_path / "touch.csv"
    path.write_text("r [mm],z [mm]\n100,0\n300,0\n300,100\n200,0\n100,100\n")
    with pytest.raises(wb.DataError, match="not simple"):
        load_outline(path)
