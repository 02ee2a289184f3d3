"""python -m rigsense.sim --out DIR --seconds S --seed N [--people 2] [--rig RIG.json] [--seat cameras]"""
import argparse
import sys

from . import simulate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rigsense.sim", description=__doc__.strip() + ": write a "
                                     "simulated session with ground truth (docs/world.md)")
    parser.add_argument("--out", required=True, help="folder to create")
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--fps", type=float, default=15.0)
    parser.add_argument("--people", type=int, default=1, choices=(1, 2),
                        help="1: the child alone; 2: the child and a therapist beside it (docs/world.md)")
    parser.add_argument("--no-therapist-face", action="store_true",
                        help="with --people 2: the cameras do not see the therapist's face")
    parser.add_argument("--scale", type=int, default=1, choices=(1, 2),
                        help="image size: 1 cameras 640x480, Kinects 320x240; 2 DREAM's 1280x960 and 640x480")
    parser.add_argument("--rig", default=None,
                        help="a rig file to render on (e.g. `rigsense-calibrate import-dream` output): its cameras "
                        "with camID 0, 1, 2 become camera0/1/2; --scale 2 renders at its image sizes, 1 at half")
    parser.add_argument("--seat", default="scenario", choices=("scenario", "cameras"),
                        help="the child's head: the script's place, or where the rig's three cameras' axes meet")
    args = parser.parse_args(argv)
    try:
        report = simulate(args.out, args.seconds, args.seed, args.fps, people=args.people,
                          therapist_face=not args.no_therapist_face, scale=args.scale, rig_file=args.rig, seat=args.seat)
    except (ValueError, OSError) as e:
        print(f"rigsense.sim: {e}", file=sys.stderr)
        return 2
    print(f"wrote {report['frames']} frames ({report['seconds']:.1f} s) to {report['directory']} "
          f"in {report['elapsed_s']:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
