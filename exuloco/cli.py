"""Command line: the one place where km/h, kN and % cross into the SI core."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _contact_curves(args) -> int:
    from contact import CONDITIONS
    from exuloco.parameters import parameter_set
    from exuloco.plots import plot_adhesion_curves, plot_peak_adhesion

    params = parameter_set(args.params)
    names = args.conditions or list(CONDITIONS)
    written = [plot_adhesion_curves(name, params, args.out) for name in names]
    written.append(plot_peak_adhesion(names, params, args.out))
    for path in written:
        print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exuloco", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    curves = sub.add_parser("contact-curves", help="plot Polach adhesion curves (PNG)")
    curves.add_argument("--out", type=Path, required=True, help="output folder")
    curves.add_argument("--params", default="gt46ace", help="parameter set name")
    curves.add_argument("--conditions", nargs="*", help="friction conditions (default: all)")
    curves.set_defaults(func=_contact_curves)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, KeyError, TypeError) as err:
        print(f"exuloco {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
