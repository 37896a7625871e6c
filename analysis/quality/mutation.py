"""exo-drake mutation (make mutation): the mutation score of the modules
that carry the paper's math, against the fast tests.

Runs mutmut 3 (the `mutation` extra, pinned: this program reads its result
files) in the source checkout: it copies the tree into mutants/ (ignored by
git), mutates the modules of [tool.mutmut] only_mutate in pyproject.toml one
change at a time, and runs the fast tests that cover each change. Then it
writes DIR/mutation.json and DIR/report.md: per module the mutants, killed,
survived and the score killed / (mutants - equivalent), and each survivor's
diff with, where tests/mutation_equivalents.yaml lists it, the reason it is
equivalent (changes no observable result). A listed mutant that now is
killed or gone is reported as stale. Exit status 1 when a module scores
below TARGET. Not in CI: a full run takes about half an hour on two cores.
"""

import json
import os
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

from exo_drake.analysis._common import (
    check_output_folder,
    finite_json,
    output_folder,
    program_main,
)

TARGET = 0.9
ROOT = Path(__file__).resolve().parents[2]
EQUIVALENTS = ROOT / "tests" / "mutation_equivalents.yaml"


def configured_modules(root=ROOT):
    """The mutated modules (paths), from pyproject's [tool.mutmut]."""
    import tomllib  # (Python 3.11+, as this program)

    pyproject = root / "pyproject.toml"
    if not pyproject.is_file():
        raise ValueError(
            f"exo-drake mutation needs the source checkout ({pyproject} not "
            "found): the installed package cannot be mutated"
        )
    config = tomllib.loads(pyproject.read_text()).get("tool", {}).get("mutmut", {})
    modules = config.get("only_mutate", [])
    if not modules:
        raise ValueError(f"{pyproject}: [tool.mutmut] only_mutate lists no module")
    return modules


def load_equivalents(path=EQUIVALENTS):
    """{mutant name: reason} of the survivors judged equivalent."""
    if not path.is_file():
        return {}
    from pydrake.common.yaml import yaml_load

    return {e["mutant"]: e["reason"] for e in yaml_load(filename=str(path)) or []}


def module_results(module, root=ROOT):
    """{mutant name: status} of one module (mutmut's status names)."""
    from mutmut.stats import status_by_exit_code

    meta = root / "mutants" / f"{module}.meta"
    if not meta.is_file():
        raise ValueError(
            f"no mutmut results for {module} ({meta}): run without --no-run"
        )
    codes = json.loads(meta.read_text())["exit_code_by_key"]
    return {name: status_by_exit_code[code] for name, code in codes.items()}


def _diff(name, module, root):
    from mutmut.mutation.diff_apply import get_diff_for_mutant

    here = Path.cwd()
    os.chdir(root)  # mutmut reads mutants/ relative to the checkout
    try:
        lines = get_diff_for_mutant(name, path=module).splitlines()
    finally:
        os.chdir(here)
    return [line for line in lines if line[:1] in "+-" and line[:3] not in "+++---"]


#: A quoted string (an f-string's body included) of one source line.
_STRING = re.compile(r"""("(?:[^"\\]|\\.)*"|'(?:[^'\\]|\\.)*')""")
MESSAGE_TEXT = (
    "changes only the text of a string (an error message's wording): the "
    "tests check that an error names the parameter and its range, not every "
    "character"
)


def text_only(diff):
    """Whether a diff's lines differ only inside string literals."""
    removed = [line[1:] for line in diff if line.startswith("-")]
    added = [line[1:] for line in diff if line.startswith("+")]

    def code(lines):
        return [_STRING.sub('""', line).strip() for line in lines]

    return len(removed) == len(added) and code(removed) == code(added)


def score(module, results, equivalents, root=ROOT):
    """Counts and the score of one module; a survivor is equivalent when
    tests/mutation_equivalents.yaml gives its reason, or by MESSAGE_TEXT."""
    counts = Counter(results.values())
    survivors = []
    for name, status in results.items():
        if status != "survived":
            continue
        diff = _diff(name, module, root)
        reason = equivalents.get(name) or (MESSAGE_TEXT if text_only(diff) else None)
        survivors.append({"mutant": name, "diff": diff, "equivalent": reason})
    equivalent = sum(1 for s in survivors if s["equivalent"])
    total = len(results) - equivalent
    # A mutant that hangs or crashes the test run is caught as well.
    killed = counts["killed"] + counts["timeout"] + counts["segfault"]
    return {
        "mutants": len(results),
        "killed": killed,
        "survived": len(survivors),
        "equivalent": equivalent,
        "other": {s: c for s, c in counts.items() if s not in ("killed", "survived")},
        "score": killed / total if total else 1.0,
        "survivors": survivors,
    }


def write_report(report, stale, out):
    lines = [
        "# Mutation score (mutmut, fast tests)",
        "",
        f"Target: at least {TARGET:.0%} of the non-equivalent mutants killed.",
        "",
        "| module | mutants | killed | survived | equivalent | score |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for module, r in report.items():
        lines.append(
            f"| {module} | {r['mutants']} | {r['killed']} | {r['survived']} | "
            f"{r['equivalent']} | {r['score']:.1%} |"
        )
    if stale:
        lines += ["", "Stale entries of mutation_equivalents.yaml: " + ", ".join(stale)]
    for module, r in report.items():
        lines += ["", f"## Survivors in {module}", ""]
        for s in r["survivors"]:
            why = f" (equivalent: {s['equivalent']})" if s["equivalent"] else ""
            lines += [f"- `{s['mutant']}`{why}", "", "  ```diff"]
            lines += [f"  {line}" for line in s["diff"]] + ["  ```"]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def run(*, out_dir="out/mutation", execute=True, max_children=None):
    modules = configured_modules()
    check_output_folder(out_dir)  # before the run, not after
    if execute:
        command = [str(Path(sys.executable).parent / "mutmut"), "run"]
        if max_children:
            command += ["--max-children", str(max_children)]
        # (Its exit status is not its verdict: the result files below are.)
        subprocess.run(command, cwd=ROOT, check=False)
    equivalents = load_equivalents()
    report, seen = {}, set()
    for module in modules:
        results = module_results(module)
        seen.update(n for n, s in results.items() if s == "survived")
        report[module] = score(module, results, equivalents)
    stale = sorted(set(equivalents) - seen)
    with output_folder(out_dir) as out:
        text, _ = finite_json({"target": TARGET, "modules": report, "stale": stale})
        (out / "mutation.json").write_text(json.dumps(text, indent=2))
        write_report(report, stale, out)
    for module, r in report.items():
        print(f"{module}: {r['score']:.1%} ({r['killed']}/{r['mutants']} killed)")
    return report


def add_arguments(parser):
    parser.add_argument("--out", dest="out_dir", default="out/mutation")
    parser.add_argument(
        "--no-run",
        dest="execute",
        action="store_false",
        help="report the results of the last mutmut run only",
    )
    parser.add_argument("--max-children", type=int, help="mutmut's parallel workers")
    return parser


def run_from_args(args):
    report = run(
        out_dir=args.out_dir, execute=args.execute, max_children=args.max_children
    )
    return 0 if all(r["score"] >= TARGET for r in report.values()) else 1


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    sys.exit(main())
