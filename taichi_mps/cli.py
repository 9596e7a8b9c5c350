"""Command line: ``taichi-mps run SCENE``, ``taichi-mps plot DIR``, ``taichi-mps bench``,
``taichi-mps validate CASE``, ``taichi-mps stress [CASE ...] [--long]``, ``taichi-mps study CASE``.

A scene script (see scenes/) defines

    PARAMETERS = {...}              # scene parameters and their defaults (optional)
    RUN = {"until": 1.0, "every": 0.02, "color": "speed"}   # (optional)
    def build(**PARAMETERS) -> (Scene, dict)   # the scene and its numerics, incl. "dt"

``--set key=value`` changes a scene parameter, ``dt`` or any numerics setting
(taichi_mps.Numerics); an unknown key is an error that lists the known ones.
"""

from __future__ import annotations

import argparse
import ast
import importlib.util
import sys
from pathlib import Path

from .numerics import Numerics


def load_scene_module(path):
    path = Path(path)
    if not path.is_file():
        raise SystemExit(f"taichi-mps: scene script {path} not found")
    spec = importlib.util.spec_from_file_location(f"scene_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    if not callable(getattr(module, "build", None)):
        raise SystemExit(f"taichi-mps: scene script {path} defines no build() function")
    if not hasattr(module, "PARAMETERS"):
        module.PARAMETERS = {}   # a scene without parameters
    return module


def _value(text: str):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def parse_settings(pairs, parameters: dict) -> tuple[dict, dict]:
    """Split ``key=value`` pairs into scene parameters and numerics (incl. dt)."""
    scene, numerics = {}, {}
    known_numerics = set(Numerics.names()) | {"dt"}
    for pair in pairs or []:
        key, sep, text = pair.partition("=")
        if not sep:
            raise SystemExit(f"taichi-mps: --set expects key=value, got {pair!r}")
        if key in parameters:
            scene[key] = _value(text)
        elif key in known_numerics:
            numerics[key] = _value(text)
        else:
            raise SystemExit(
                f"taichi-mps: unknown --set key {key!r}. Scene parameters: "
                f"{sorted(parameters)}; numerics: {sorted(known_numerics)}"
            )
    return scene, numerics


def scene_parameters(module, settings=()) -> tuple[dict, dict]:
    """The scene parameters in force (defaults updated by ``--set``) and the numerics set."""
    scene_params, numerics = parse_settings(settings, module.PARAMETERS)
    return {**module.PARAMETERS, **scene_params}, numerics


def make_simulation(module, settings=(), arch: str = "cpu", deterministic: bool = False):
    from .simulation import Simulation

    parameters, numerics = scene_parameters(module, settings)
    built = module.build(**parameters)
    if not (isinstance(built, tuple) and len(built) == 2 and isinstance(built[1], dict)
            and "dt" in built[1]):
        raise ValueError("the scene script's build() must return (scene, numerics), the "
                         "numerics a dict with the time step, e.g. {'dt': 1e-4}")
    scene, scene_numerics = built
    numerics = {**scene_numerics, **numerics}
    dt = numerics.pop("dt")
    return Simulation(scene, dt=dt, arch=arch, deterministic=deterministic, **numerics)


def preset_settings(name, scene=None) -> list:
    """``key=value`` pairs of a preset (taichi_mps.presets) for the scene script ``scene``,
    to go ahead of ``--set``."""
    from .presets import preset

    stem = Path(scene).stem if scene else None
    return [] if name is None else [f"{k}={v!r}" for k, v in preset(name, stem).items()]


def cmd_run(args) -> int:
    from .checkpoint import CheckpointMismatch
    from .simulation import SimulationError

    try:
        args.set = preset_settings(args.preset, args.scene) + (args.set or [])
    except ValueError as e:
        print(f"taichi-mps: {e}", file=sys.stderr)
        return 2
    module = load_scene_module(args.scene)
    run_defaults = getattr(module, "RUN", {})
    until = args.until if args.until is not None else run_defaults.get("until", 1.0)
    every = args.every
    if every is None and not args.resume:
        every = run_defaults.get("every", until / 50)
    color = args.color or run_defaults.get("color", "speed")
    if args.resume and args.out and Path(args.out).resolve() != Path(args.resume).resolve():
        print(f"taichi-mps: --resume {args.resume} continues the run in that folder; "
              f"--out {args.out} names another", file=sys.stderr)
        return 2
    out = Path(args.resume or args.out or Path("renders") / Path(args.scene).stem)
    # checked again against the run's time by output.run; here before any kernel is built
    for name, value in (("until", until), ("every", every)):
        if value is not None and not value > 0.0:
            print(f"taichi-mps: {name} must be a time > 0 s, got {value}", file=sys.stderr)
            return 2
    try:
        sim = make_simulation(module, args.set, arch=args.arch, deterministic=args.deterministic)
    except ValueError as e:
        print(f"taichi-mps: invalid scene or settings: {e}", file=sys.stderr)
        return 2
    parameters, _ = scene_parameters(module, args.set)
    identity = {"scene script": Path(args.scene).name,
                **{f"scene parameter {k}": v for k, v in parameters.items()}}
    step = (f"dt <= {sim.dt:g} s at Courant {sim.numerics.adaptive_courant:g}" if sim.adaptive
            else f"dt = {sim.dt:g} s")
    print(f"{Path(args.scene).name}: {sim.fluid_count} fluid / {sim.particles.count[None]} "
          f"particles, {step}, effects: {', '.join(sim.effects)}")
    resume_hint = (f"taichi-mps run {args.scene} --resume {out}"
                   + "".join(f" --set {s}" for s in args.set or [])
                   + (" --deterministic" if args.deterministic else "") + " [--until T]")
    try:
        same_color = color == run_defaults.get("color", "speed")
        summary = sim.run(until=until, every=every, out=out, color=color,
                          color_range=run_defaults.get("color_range") if same_color else None,
                          video=not args.no_video, progress=not args.no_progress,
                          vtu=not args.no_vtu, probe_steps=args.probe_steps,
                          checkpoint_every=args.checkpoint_every,
                          resume=bool(args.resume), identity=identity)
    except (CheckpointMismatch, FileNotFoundError, ValueError) as e:
        print(f"taichi-mps: cannot run: {e}", file=sys.stderr)
        return 2
    except SimulationError as e:
        print(f"taichi-mps: run stopped at {e}\n  frames and stats so far, failure.txt and "
              f"failure_last_good.npz are in {out}; checkpoint.npz holds the last checkpointed "
              "frame", file=sys.stderr)
        return 3
    except KeyboardInterrupt as e:
        print(f"\ntaichi-mps: {e or 'interrupted'}; frames, stats and checkpoint.npz are in {out}."
              f"\n  continue with: {resume_hint}", file=sys.stderr)
        return 130
    wall = summary["wall_seconds"]
    print(f"done: {summary['steps']} steps in {wall:.1f} s "
          f"({summary['steps'] / max(wall, 1e-9):.1f} steps/s), {summary['frames']} frames, "
          f"video {summary['video']}, ParaView {summary['pvd']}, stats {out / 'stats.csv'}")
    return 0


def cmd_plot(args) -> int:
    from .plots import plot_run

    try:
        written = plot_run(args.dir)
    except FileNotFoundError as e:
        print(f"taichi-mps: {e}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    return 0


def cmd_bench(args) -> int:
    from .bench import main as bench_main

    return bench_main(sizes=args.sizes, steps=args.steps, arch=args.arch, out=args.out)


def cmd_validate(args) -> int:
    try:
        return _validate(args)
    except ValueError as e:   # inputs are checked as each case builds its first scene
        print(f"taichi-mps: validate {args.case}: {e}", file=sys.stderr)
        return 2


def _validate(args) -> int:
    import json

    from . import validation

    out = Path(args.out or f"renders/{args.case}")
    settings = {}
    for pair in args.set or []:
        key, _, text = pair.partition("=")
        settings[key] = _value(text)
    if args.case == "hydrostatic":
        for spacing in args.spacings or (0.01, 0.005):
            result = validation.hydrostatic(spacing=spacing, until=args.until or 1.0, out=out,
                                            **settings)
            print(json.dumps(result))
    elif args.case == "poiseuille":
        until = args.until or 15.0
        models = [settings.pop("wall_layers")] if "wall_layers" in settings else [4, 1]
        results = []
        for layers in models:
            results.append(validation.poiseuille(until=until, window=(until - 0.2, until),
                                                 out=out, wall_layers=layers, **settings))
            print(json.dumps({k: v for k, v in results[-1].items() if k not in ("y", "u")}))
        print(f"wrote {validation.poiseuille_profiles(results, out)}")
    elif args.case == "laplace":
        from . import validation_bubbles

        for cells in args.resolutions or (12, 20):
            result = validation_bubbles.laplace(cells=cells, out=out, **settings)
            print(json.dumps(result))
    elif args.case == "bubble_rise":
        from . import validation_bubbles

        results = []
        for case in args.cases or ("ellipsoidal", "sphere", "sphere-cap"):
            results.append(validation_bubbles.bubble_rise(
                case=case, until=args.until or 0.2, out=out, **settings))
            print(json.dumps({k: v for k, v in results[-1].items()
                              if k not in validation_bubbles.SERIES}))
        # a run that broke down: its shape 10 ms before, not the broken state
        before = {r["case"]: r["time"] - 0.01 for r in results if r["stopped_by"].startswith("error")}
        print(f"wrote {validation_bubbles.shapes_figure(results, out, at=before)} and "
              f"{validation_bubbles.velocity_figure(results, out)}")
    elif args.case == "hysing":
        from . import validation_bubbles

        result = validation_bubbles.hysing(until=args.until or 3.0, out=out, **settings)
        print(json.dumps({k: v for k, v in result.items()
                          if k not in validation_bubbles.HYSING_SERIES}))
        print(f"wrote {out / ('case%d.png' % result['case'])}")
    else:
        runs = validation.dam_break(resolutions=args.resolutions or (20, 40),
                                    until=args.until or 1.0, out=out, **settings)
        for r in runs:
            m = r["measured"]
            print(f"a/l0 = {r['resolution']}: front Z = {r['Z'][-1]:.3f} at T = {r['T'][-1]:.3f}; "
                  f"against the measured front (T <= {m['T'][-1]:.2f}): mean {m['mean']:+.3f}, "
                  f"rms {m['rms']:.3f} (units of a)")
        print(f"wrote {out / 'front.csv'} and {out / 'front.png'}")
    return 0


def cmd_stress(args) -> int:
    from .stress_report import main as stress_main

    _, numerics = parse_settings(args.set, {})
    try:
        if "dt" in numerics:
            raise ValueError("stress --set takes numerics settings; each case sets its own dt")
        Numerics().replace(**numerics)   # a bad value stops here, before any case is built
        return stress_main(cases=args.cases, long=args.long, out=args.out, numerics=numerics)
    except ValueError as e:
        print(f"taichi-mps: {e}", file=sys.stderr)
        return 2


def cmd_study(args) -> int:
    command = "taichi-mps study " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["study"] else ""
    if args.case == "scaling":
        from .scaling import DEFAULT_RESOLUTIONS, run_scaling

        run_scaling(resolutions=args.resolutions or DEFAULT_RESOLUTIONS, steps=args.steps,
                    out=args.out, command=command)
        return 0
    from . import study

    case = study.CASES[args.case]()
    try:
        study.select_variants(case, args.knobs)
    except ValueError as e:
        print(f"taichi-mps: {e}", file=sys.stderr)
        return 2
    if args.replot:
        try:
            print(f"wrote {study.replot(case, args.out)}")
        except ValueError as e:
            print(f"taichi-mps: {e}", file=sys.stderr)
            return 2
        return 0
    study.run_study(case, out=args.out, knobs=args.knobs, command=command)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="taichi-mps", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a scene script: frames, snapshots, stats, video")
    run.add_argument("scene", help="path to a scene script, e.g. scenes/dam_break.py")
    run.add_argument("--until", type=float, help="end time [s] (scene default)")
    run.add_argument("--every", type=float, help="output interval [s] (scene default)")
    run.add_argument("--out", help="output folder (default renders/<scene>)")
    run.add_argument("--arch", choices=["cpu", "cuda"], default="cpu")
    run.add_argument("--color", choices=["speed", "pressure", "kind"], help="frame colouring")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="scene parameter, dt or numerics setting (repeatable)")
    run.add_argument("--preset", metavar="NAME",
                     help="numerics preset from the measured accuracy/time fronts: fast, balanced "
                          "or accurate (taichi_mps/presets.py); --set overrides it")
    run.add_argument("--deterministic", action="store_true",
                     help="one CPU thread: bitwise-identical results for the same inputs "
                          "(cost: see BENCHMARKS.md)")
    run.add_argument("--resume", metavar="DIR",
                     help="continue the run in DIR from its checkpoint.npz (same scene and --set)")
    run.add_argument("--probe-steps", type=int, metavar="N",
                     help="sample the scene's probes every N steps (default: at every frame)")
    run.add_argument("--checkpoint-every", type=int, default=1, metavar="K",
                     help="write checkpoint.npz every K frames (default 1; always at the end and on Ctrl-C)")
    run.add_argument("--no-vtu", action="store_true", help="no ParaView files (frame_*.vtu, frames.pvd)")
    run.add_argument("--no-video", action="store_true")
    run.add_argument("--no-progress", action="store_true")
    run.set_defaults(func=cmd_run)

    plot = sub.add_parser("plot", help="plot a run's stats.csv and probes to DIR/plots/*.png")
    plot.add_argument("dir", help="the run's output folder (holds stats.csv)")
    plot.set_defaults(func=cmd_plot)

    bench = sub.add_parser("bench", help="dam-break throughput at three resolutions")
    bench.add_argument("--sizes", type=int, nargs="+", default=None,
                       help="column widths in particles (default 20 40 70: ~1.5k/5k/16k particles)")
    bench.add_argument("--steps", type=int, default=300, help="timed steps per size")
    bench.add_argument("--arch", choices=["cpu", "cuda"], default="cpu")
    bench.add_argument("--out", default=None, help="also write the table as CSV here")
    bench.set_defaults(func=cmd_bench)

    validate = sub.add_parser("validate", help="run a validation case: numbers + plot")
    validate.add_argument("case", choices=["hydrostatic", "dam_break", "poiseuille", "laplace",
                                           "bubble_rise", "hysing"])
    validate.add_argument("--until", type=float)
    validate.add_argument("--spacings", type=float, nargs="+", help="hydrostatic: l0 values")
    validate.add_argument("--resolutions", type=int, nargs="+",
                          help="dam break: a / l0 values; laplace: R / l0 values")
    validate.add_argument("--cases", nargs="+", choices=["ellipsoidal", "sphere", "sphere-cap"],
                          help="bubble_rise: which of the paper's cases")
    validate.add_argument("--out")
    validate.add_argument("--set", action="append", metavar="KEY=VALUE",
                          help="scene parameter or numerics setting (repeatable)")
    validate.set_defaults(func=cmd_validate)

    stress = sub.add_parser("stress", help="hard cases with pass criteria: table, CSV/JSON, frames")
    stress.add_argument("cases", nargs="*", metavar="CASE",
                        help="cases to run (default: all; see taichi_mps/stress_cases.py)")
    stress.add_argument("--long", action="store_true",
                        help="the long versions (minutes each; default: the short ones)")
    stress.add_argument("--out", default="renders/stress", help="results folder")
    stress.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="numerics setting for every case, over the case's own (repeatable)")
    stress.set_defaults(func=cmd_stress)

    study = sub.add_parser("study", help="accuracy against wall time: sweep the numerical knobs "
                                         "(CSV, table, Pareto plot), or cost against size (scaling)")
    study.add_argument("case", choices=["hydrostatic", "poiseuille", "dam_break", "laplace",
                                        "bubble_rise", "scaling"])
    study.add_argument("--knobs", nargs="+", metavar="KNOB",
                       help="only these knobs (resolution solver tolerance source_term gradient wall_layers "
                            "time_step curvature_smoothing; default all)")
    study.add_argument("--out", default="docs", help="output folder (default docs/)")
    study.add_argument("--resolutions", type=int, nargs="+", help="scaling: dam-break a/l0 values")
    study.add_argument("--steps", type=int, default=150, help="scaling: timed steps per size")
    study.add_argument("--replot", action="store_true",
                       help="only redraw study_<case>.png from the CSV in --out (no runs)")
    study.set_defaults(func=cmd_study)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
