"""The ``pdeband`` command.

Subcommands:

* ``pdeband surface [SCENE] [--set section.key=value ...] [--json] [--plot FILE]``:
  solve the free surface of a scene (default: the thesis base case) and print
  its landmarks.
* ``pdeband scenes``: list the shipped presets.

Errors caused by input exit with status 2 and one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .errors import PdebandError
from .scene import DEFAULT_SCENE, list_presets, load_scene
from .surface import ROTATION_READINGS


def _add_scene_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scene", nargs="?", default=None,
        help=f"preset name or TOML file (default: {DEFAULT_SCENE})",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override a scene key, e.g. --set operation.rpm=40 (repeatable)",
    )


def _surface(args: argparse.Namespace) -> int:
    scene = load_scene(args.scene, args.overrides)
    model = scene.surface_model()
    mean_friction = scene.mixture.mean_friction
    profile = model.solve(mean_friction, rtol=scene.surface.rtol)
    result = profile.summary()
    result["K_critical"] = model.critical_K(mean_friction)
    result["fill"] = scene.operation.fill
    result["scene"] = scene.name
    if args.plot:
        from .plotting import plot_free_surfaces

        figure = plot_free_surfaces(
            profile, labels=[f"{scene.name}: {model.name}, mu = {mean_friction:.3g}"]
        )
        figure.savefig(args.plot, dpi=120)
        result["plot"] = args.plot
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    radius = scene.drum.radius

    def point(xy):
        return (
            f"x = {xy[0]:+.4f}, y = {xy[1]:+.4f}   "
            f"(X = {xy[0] * radius:+.4f} m, Y = {xy[1] * radius:+.4f} m)"
        )

    lines = [
        f"scene          {scene.name}: {scene.description}",
        f"model          {model.name}, reading '{model.reading}' "
        f"({ROTATION_READINGS[model.reading]})",
        f"mean friction  {mean_friction:.4g}",
        f"K              {result['K']:.4g}   (critical K {result['K_critical']:.4g})",
        f"toe            {point(result['toe'])}",
        f"shoulder       {point(result['shoulder'])}",
        f"inflection     {point(result['inflection'])}",
        f"max slope      {result['max_slope']:.4f} at x = {result['max_slope_at']:+.4f}",
        f"dilated fill   {result['dilated_fill']:.6f} (requested {scene.operation.fill:.6g})",
        f"asymmetry      {result['asymmetry']:+.4f} (area above minus below the chord, "
        f"over their sum)",
    ]
    if args.plot:
        lines.append(f"picture        {args.plot}")
    print("\n".join(lines))
    return 0


def _scenes(args: argparse.Namespace) -> int:
    presets = list_presets()
    if args.json:
        print(json.dumps(presets, indent=2))
        return 0
    width = max(len(name) for name in presets)
    for name, description in presets.items():
        print(f"{name:<{width}}  {description}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pdeband`` command.

    Returns:
        argparse.ArgumentParser: The parser with all subcommands.
    """
    parser = argparse.ArgumentParser(
        prog="pdeband",
        description="Axial segregation of granular mixtures in rotating drums.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    surface = sub.add_parser(
        "surface", help="solve the free surface of a scene",
        description="Solve the drum's free surface (thesis chapter 3) and print its landmarks "
        "(coordinates normalised by the drum radius).",
    )
    _add_scene_arguments(surface)
    surface.add_argument("--json", action="store_true", help="print one JSON object")
    surface.add_argument("--plot", metavar="FILE", help="draw the profile into FILE (PNG, PDF)")
    surface.set_defaults(handler=_surface)

    scenes = sub.add_parser("scenes", help="list the shipped preset scenes")
    scenes.add_argument("--json", action="store_true", help="print one JSON object")
    scenes.set_defaults(handler=_scenes)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pdeband`` command.

    Args:
        argv: Arguments without the program name; ``None`` reads ``sys.argv``.

    Returns:
        int: The exit status (0 success, 2 bad input).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except PdebandError as err:
        print(f"pdeband: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
