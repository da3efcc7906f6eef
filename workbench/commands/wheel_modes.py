"""``workbench wheel-modes``: the wheel modal model from the project's FE (the shipped default): the updated wheelset
(default), the first-generation clamped wheel (``--fe wheel``) or a user's cross-section outline (``--outline FILE
--contact R,Z``, clamped wheel)."""
from __future__ import annotations

import argparse
from pathlib import Path


def _point_mm(text: str) -> tuple[float, float]:
    try:
        r, z = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected R,Z in mm (e.g. 458,105), got {text!r}") from None
    return r * 1e-3, z * 1e-3


def register(sub) -> None:
    p = sub.add_parser("wheel-modes", help="build the wheel modal model from the axisymmetric FE (Sec. 4.2 rules)")
    p.add_argument("--out", type=Path, required=True, help="CSV file to write (load_wheel_modes schema)")
    p.add_argument("--frequencies", choices=("measured", "fe", "paper_fe"), default="measured",
                   help="measured Table 2 frequency where matched (default), our FE, or the paper's FE column")
    p.add_argument("--mode-0c-mass", type=float, help="modal mass of the (0,C) wheelset torsion [kg] (default: "
                                                      "the wheelset FE's at the contact; --fe wheel: 2 J / R^2)")
    p.add_argument("--fe", choices=("wheelset", "wheel"), default=None,
                   help="the FE: the updated wheelset (data/wheel/wheelset_update.json) or the first-generation "
                        "clamped wheel (default WheelGeometry; --outline implies it); default "
                        "workbench.wheel_model.DEFAULT_FE")
    p.add_argument("--unobserved", choices=("include", "downweight", "exclude"), default="include",
                   help="wheelset FE: the FE modes with a clear contact peak that Table 2 does not report "
                        "(default include; recorded in the file header)")
    p.add_argument("--refine", type=int, default=1, help="mesh refinement factor of the parametric wheel (default 1)")
    p.add_argument("--outline", type=Path, help="cross-section outline CSV (r [mm], z [mm]: closed polygon) to "
                                                "mesh with gmsh instead of the parametric wheel")
    p.add_argument("--contact", type=_point_mm, metavar="R,Z",
                   help="contact point on the tread in mm, e.g. 458,105 (required with --outline)")
    p.add_argument("--element-size", type=float, default=10.0, metavar="MM",
                   help="gmsh element size of the outline mesh in mm (default 10)")
    p.add_argument("--rim-radius", type=float, metavar="MM",
                   help="outline: radius where the rim begins in mm (default: from the section width)")
    p.set_defaults(func=run)


def check(args) -> None:
    """The options and the output file, before any work."""
    from ..io.atomic import check_output_file
    from ._options import in_range, number
    check_output_file(args.out)
    in_range("--mode-0c-mass", args.mode_0c_mass, "modal_mass")
    number("--refine", args.refine, low=1, high=6, unit="1", integer=True,
           why="the element count grows as refine^2: 6 gives 36 times the default mesh")
    number("--element-size", args.element_size, low=1.0, high=200.0, unit="mm",
           why="the element count of the outline mesh grows as 1/size^2: 1 mm gives about 1e5 elements")
    number("--rim-radius", args.rim_radius, low=0.0, high=1000.0, low_open=True, unit="mm",
           why="railway wheels are 0.3 to 1.5 m in diameter")
    if args.contact is not None:
        number("--contact", args.contact[0] * 1e3, low=0.0, high=1000.0, low_open=True, unit="mm",
               why="R: railway wheels are 0.3 to 1.5 m in diameter")
        number("--contact", args.contact[1] * 1e3, low=-1000.0, high=1000.0, unit="mm",
               why="Z: a wheel section is some 0.1-0.2 m wide")


def run(args) -> int:
    from ..io.atomic import atomic_file
    from ..io.modal import write_wheel_modes
    from ..wheel_model import build_wheel_modes, comment_for
    check(args)
    kwargs = {}
    if args.outline is not None:
        kwargs = dict(outline=args.outline, contact=args.contact, element_size=args.element_size * 1e-3,
                      rim_radius=None if args.rim_radius is None else args.rim_radius * 1e-3)
    elif args.contact is not None or args.rim_radius is not None:
        from ..errors import ModelError
        raise ModelError("contact" if args.contact is not None else "rim_radius", "only with --outline")
    if args.outline is not None and args.fe == "wheelset":
        from ..errors import ModelError
        raise ModelError("fe", "a drawn outline is meshed as the clamped wheel: use --fe wheel (or leave it out)")
    from ..wheel_model import DEFAULT_FE
    fe = args.fe or ("wheel" if args.outline is not None else DEFAULT_FE)
    if fe == "wheelset":
        kwargs["unobserved"] = args.unobserved
    ds = build_wheel_modes(frequencies=args.frequencies, mode_0C_mass=args.mode_0c_mass, refine=args.refine,
                           fe=fe, **kwargs)
    with atomic_file(args.out) as tmp:
        write_wheel_modes(ds, tmp, comment=comment_for(ds))
    print(f"{ds.sizes['mode']} modes ({ds.attrs['frequencies']} frequencies), (0,C) modal mass "
          f"{ds.attrs['mode_0C_mass']:.1f} kg; wrote {args.out}")
    return 0
