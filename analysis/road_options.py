"""The CLI's road options: ``--road NAME`` and the shape options of each profile."""

from __future__ import annotations

import argparse

from wheelhop.model.errors import ParameterError
from wheelhop.model.parameters import ISO8608, Parameters, ProfileDefaults
from wheelhop.model.roads import (
    CosineBump,
    ISO8608Profile,
    ParabolicBump,
    Pothole,
    RampedStep,
    RoadProfile,
    Sine,
    TabularProfile,
)

ROADS = ("bump", "cosine-bump", "step", "pothole", "sine", "iso8608", "csv")


def add_road_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--road`` and its shape options to a parser."""
    group = parser.add_argument_group("road profile")
    group.add_argument("--road", default="bump", help=f"one of {', '.join(ROADS)} (default: the paper's parabolic bump)")
    group.add_argument("--height", type=float, help="bump or step height, pothole depth [m] (default hE)")
    group.add_argument("--length", type=float, help="bump, pothole or ramp length [m] (default LE)")
    group.add_argument("--start", type=float, help="distance before the feature [m] (default V t0)")
    group.add_argument("--amplitude", type=float, help="sine amplitude [m]")
    group.add_argument("--wavelength", type=float, help="sine wavelength [m]")
    group.add_argument("--class", dest="road_class", default="C", help="ISO 8608 class A-H (iso8608)")
    group.add_argument("--seed", type=int, default=0, help="seed of the random road (iso8608)")
    group.add_argument("--profile", metavar="CSV", help="measured profile, columns distance_m,height_m (csv)")


def road_from_args(args: argparse.Namespace, params: Parameters) -> RoadProfile:
    """The road profile the options describe; lengths default to the paper's bump."""
    name = args.road
    b = params.bump
    height = b.hE if args.height is None else args.height
    length = b.LE if args.length is None else args.length
    start = params.run.V * b.t0 if args.start is None else args.start
    shapes = ProfileDefaults()
    if name == "bump":
        return ParabolicBump(length, height, start)
    if name == "cosine-bump":
        return CosineBump(length, height, start)
    if name == "step":
        return RampedStep(height, length, start)
    if name == "pothole":
        return Pothole(height, length, shapes.pothole_edge, start)
    if name == "sine":
        amplitude = shapes.sine_amplitude if args.amplitude is None else args.amplitude
        wavelength = shapes.sine_wavelength if args.wavelength is None else args.wavelength
        return Sine(amplitude, wavelength, 0.0 if args.start is None else args.start)
    if name == "iso8608":
        ISO8608().gd_n0(args.road_class)
        return ISO8608Profile(args.road_class, params.run.V * params.run.tmax + ISO8608().dx, seed=args.seed)
    if name == "csv":
        if not args.profile:
            raise ParameterError("--profile", None, "is required with --road csv")
        return TabularProfile.from_csv(args.profile)
    raise ParameterError("--road", name, f"must be one of {', '.join(ROADS)}")
