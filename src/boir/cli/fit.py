"""``boir fit``: learn recognisers' parameters from trials, cross-validated on held-out trials."""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from boir.cli.fitdata import add_data_options, add_dist_options, load_data, runner_from_args
from boir.cli.options import InputPaths, add_subcommand, parse_methods
from boir.cli.output import format_table, output_folder
from boir.errors import MissingExtraError, ParameterError
from boir.fitting.cv import (
    CVRow,
    cross_validate,
    group_folds,
    in_sample_rows,
    kfold_folds,
    objective_profile,
)
from boir.fitting.plan import MethodFit, fit
from boir.fitting.space import WEIGHTINGS, fit_space
from boir.io.fitfiles import fit_record, write_cv_csv, write_fit_json
from boir.io.groupsfile import read_groups_csv
from boir.io.outdir import check_output_folder
from boir.io.paramsfile import write_variants
from boir.scoring.evaluation import MethodConfig, Variant
from boir.trial import Trial

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(
        sub,
        "fit",
        run,
        InputPaths(
            "data",
            "DATA",
            "boir trial folders and/or the authors' data_collection folder",
            many=True,
        ),
        quiet="print nothing but errors and warnings",
    )
    add_data_options(parser, "fit")
    parser.add_argument(
        "--by",
        choices=["scenario"],
        help="fit one parameter set per scenario (default: one pooled set)",
    )
    folds = parser.add_mutually_exclusive_group()
    folds.add_argument(
        "--cv", type=int, metavar="K", help="K-fold cross-validation over trials (default 5)"
    )
    folds.add_argument(
        "--groups",
        type=Path,
        metavar="CSV",
        help="leave-one-group-out cross-validation; CSV columns scenario,trial,group",
    )
    parser.add_argument(
        "--objective", choices=["logloss"], default="logloss", help="what to minimise (logloss)"
    )
    parser.add_argument(
        "--weighting",
        choices=WEIGHTINGS,
        default="step",
        help="every step counts equally (step, default) or every trial does (trial)",
    )
    parser.add_argument("--starts", type=int, default=4, metavar="N", help="L-BFGS-B starts (4)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of starts and folds")
    add_dist_options(parser)
    parser.add_argument(
        "--name",
        metavar="NAME",
        help="name of the fitted variant (default METHOD-fit; one method only)",
    )
    parser.add_argument("--out", required=True, type=Path, metavar="FIT_DIR", help="output folder")
    parser.add_argument("--force", action="store_true", help="write into a non-empty FIT_DIR")


def _defaults_for(authors: bool) -> Any:
    # The paper's per-scenario RBII-1 rates and AIRM's 10-step window belong to the authors'
    # recordings only (MethodConfig.paper); elsewhere the registry's defaults.
    config = MethodConfig.paper() if authors else MethodConfig()

    def defaults(method: str, scenario: str) -> Mapping[str, float]:
        params = config.params_for(method, scenario).to_dict()
        return {k: float(v) for k, v in params.items() if v is not None}

    return defaults


def variant_names(methods: Sequence[str], name: str | None) -> dict[str, str]:
    """Each fitted method's variant name."""
    if name is not None and len(methods) > 1:
        raise ParameterError("--name: names one variant; with several methods they are METHOD-fit")
    if name is not None and name in methods:
        raise ParameterError(f"--name: {name!r} is a method's own name; choose another")
    return {m: (name if name is not None else f"{m}-fit") for m in methods}


def variants_of(
    fits: Sequence[MethodFit], names: Mapping[str, str], by_scenario: bool
) -> list[Variant]:
    """The in-sample fits as named variants (per scenario where fitted per scenario)."""
    params: dict[str, dict[str, Any]] = {}
    per_scenario: dict[str, dict[str, dict[str, Any]]] = {}
    base: dict[str, str] = {}
    for f in fits:
        if f.fold != "all":
            continue
        name = names[f.method]
        base[name] = f.method
        if by_scenario:
            per_scenario.setdefault(name, {})[f.scenario] = dict(f.params)
        else:
            params[name] = dict(f.params)
    return [
        Variant(name, method, params.get(name, {}), per_scenario.get(name, {}))
        for name, method in base.items()
    ]


def _num(value: float) -> str:
    return "inf" if math.isinf(value) else f"{value:.4g}"


def fit_table(fits: Sequence[MethodFit]) -> tuple[list[str], list[list[str]]]:
    """The in-sample fits as text rows (values flagged where they hit a bound)."""
    header = ["scenario", "method", "fitted (fit space)", "paper's terms", "log-loss", "bounds"]
    rows = []
    for f in fits:
        if f.fold != "all":
            continue
        values = ", ".join(
            f"{k}={_num(v)}{' *' if k in f.bounds_hit else ''}" for k, v in f.values.items()
        )
        terms = ", ".join(f"{k}={_num(v)}" for k, v in f.params.items() if k not in f.values)
        rows.append(
            [
                f.scenario,
                f.method,
                values,
                terms,
                f"{_num(f.default_objective)} -> {_num(f.objective)}",
                "hit: " + ", ".join(f.bounds_hit) if f.bounds_hit else "",
            ]
        )
    return header, rows


def cv_table(rows: Sequence[CVRow]) -> tuple[list[str], list[list[str]]]:
    """cv.csv as text rows."""
    header = ["fold", "scenario", "variant", "trials", "accuracy", "log-loss", "earliness"]
    return header, [
        [
            r.fold,
            r.scenario,
            r.variant,
            str(r.n_trials),
            f"{r.accuracy:.2f}",
            f"{r.logloss:.4f}",
            f"{r.earliness:.3f}",
        ]
        for r in rows
    ]


def _report(
    folder: Path,
    trials: Sequence[Trial],
    fits: Sequence[MethodFit],
    cv_rows: Sequence[CVRow],
    in_sample: Sequence[CVRow],
    title: str,
) -> list[Path]:
    from boir.report.fitreport import profile_figure, write_fit_index

    written: list[Path] = []
    figures: list[tuple[str, str]] = []
    notes: list[str] = []
    try:
        for f in fits:
            if f.fold != "all" or "switch_probability" not in f.values:
                continue
            chosen = [t for t in trials if f.scenario in ("*", t.scenario)]
            grid, values = objective_profile(chosen, f)
            name = f"profile_{f.method}_{'all' if f.scenario == '*' else f.scenario}.png"
            profile_figure(
                folder / name,
                grid,
                values,
                parameter="switch_probability",
                fitted=f.values["switch_probability"],
                default=fit_space(f.method, n_goals=min(t.n_goals for t in chosen)).defaults[
                    "switch_probability"
                ],
                title=f"{f.method}, scenario {f.scenario}: objective along Δ",
            )
            written.append(folder / name)
            figures.append(
                (
                    name,
                    f"{f.method}, scenario {f.scenario}: training log-loss along "
                    "Δ, the other parameters at their fitted values",
                )
            )
    except MissingExtraError as err:
        notes.append(str(err))
    head, rows = fit_table(fits)
    cv_head, cv = cv_table(cv_rows)
    own_head, own = cv_table(in_sample)
    written.append(
        write_fit_index(
            folder,
            title=title,
            intro="Fitted parameters (* marks a value at a bound of its box), and the default "
            "and fitted variants on each held-out fold.",
            sections=[
                ("Parameters", head, rows),
                ("Cross-validation (held-out trials)", cv_head, cv),
                ("In sample (the trials of each fit)", own_head, own),
            ],
            figures=figures,
            notes=notes,
        )
    )
    return written


def run(args: argparse.Namespace) -> int:
    """Run ``boir fit``.

    Fit each method's identifiable parameters (BOIR: angle rate per degree, path rate per
    metre and the switch probability Δ) by minimising the log-loss of the true goal with
    multi-start L-BFGS-B, on anything evaluate or reproduce reads. Writes params.yaml (a
    variant per method, usable with --params), fit.json, cv.csv (default and fitted variant
    on each held-out fold), boir-run.json and index.html.
    """
    methods = parse_methods(args.methods)
    names = variant_names(methods, args.name)
    check_output_folder(args.out, force=args.force)
    groups = None if args.groups is None else read_groups_csv(args.groups)
    data = load_data(args.data, args.truth)
    trials = data.trials
    if groups is not None:
        folds = group_folds(trials, groups)
    else:
        folds = kfold_folds(trials, 5 if args.cv is None else args.cv, seed=args.seed)
    by_scenario = args.by == "scenario"
    with runner_from_args(args) as runner:
        fits = fit(
            trials,
            methods,
            folds=folds,
            by_scenario=by_scenario,
            starts=args.starts,
            seed=args.seed,
            weighting=args.weighting,
            clicks_from_truth=data.clicks_from_truth,
            runner=runner,
        )
    defaults = _defaults_for(data.authors)
    cv_rows = cross_validate(trials, fits, folds, names=names, defaults=defaults)
    in_sample = in_sample_rows(trials, fits, names=names, defaults=defaults)
    variants = variants_of(fits, names, by_scenario)
    config = MethodConfig.paper() if data.authors else MethodConfig()
    config = MethodConfig(
        params=config.params,
        per_scenario=config.per_scenario,
        variants={v.name: v for v in variants},
    )
    options = {
        "fit": {
            "methods": list(methods),
            "by": args.by,
            "cv": None if args.groups else (5 if args.cv is None else args.cv),
            "groups": None if args.groups is None else str(args.groups),
            "objective": args.objective,
            "weighting": args.weighting,
            "starts": args.starts,
            "workers": args.workers,
            "scheduler": args.scheduler,
        }
    }
    with output_folder(
        args,
        inputs=[
            *args.data,
            *([args.truth] if args.truth else []),
            *([args.groups] if args.groups else []),
        ],
        config=config,
        methods=[*methods, *(v.name for v in variants)],
        seeds={"seed": args.seed},
        extra=options,
    ) as staging:
        write_variants(staging / "params.yaml", variants)
        write_cv_csv(staging / "cv.csv", cv_rows)
        recorded = {k: getattr(args, k) for k in ("weighting", "by", "starts", "seed")}
        write_fit_json(
            staging / "fit.json", fit_record(fits, folds, in_sample=in_sample, **recorded)
        )
        _report(
            staging,
            trials,
            fits,
            cv_rows,
            in_sample,
            f"boir fit of {' '.join(map(str, args.data))}",
        )
    if not args.quiet:
        head, rows = fit_table(fits)
        print("Fitted parameters (* at a bound of its box)\n" + format_table(head, rows))
        cv_head, cv = cv_table(cv_rows)
        print("\nHeld-out folds\n" + format_table(cv_head, cv))
        hit = sorted({f"{f.method}.{p}" for f in fits if f.fold == "all" for p in f.bounds_hit})
        if hit:
            print(f"\nnote: at a bound of its box: {', '.join(hit)}")
        print(f"\nwrote {args.out}")
    return 0
