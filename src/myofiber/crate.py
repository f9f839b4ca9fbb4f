"""A Workflow Run RO-Crate (https://w3id.org/ro/wfrun/workflow/0.5) of one
pipeline run: the output root (`results/`, `results/quick/`) becomes the
crate.  It holds every file of the run, a copy of the workflow definition
and configuration (`workflow/` inside the crate: the Snakefile, its rules,
schemas and environment, `config/` with the parameter files), one
CreateAction for the run (instrument: the workflow; object: the
configuration; result: every output), the software versions and, per
NetCDF file, what its provenance says: parameter hash and recipe,
condition, protocol, git commit, creation time and the files it was made
from (`isBasedOn`, the lineage).

Needs the `rocrate` library (pinned in environment.txt)."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from . import __version__, io

__all__ = ["build_crate", "WORKFLOW_FILES", "PROFILES"]

# the workflow definition and configuration copied into the crate
WORKFLOW_FILES = ("Snakefile", "workflow/rules", "workflow/schemas", "workflow/envs", "workflow/report",
                  "config", "environment.txt")
PROFILES = {
    "https://w3id.org/ro/wfrun/process/0.5": "Process Run Crate",
    "https://w3id.org/ro/wfrun/workflow/0.5": "Workflow Run Crate",
    "https://w3id.org/workflowhub/workflow-ro-crate/1.0": "Workflow RO-Crate",
}
METADATA = "ro-crate-metadata.json"
COPY = "workflow"  # the copy's directory inside the crate
FORMATS = {".nc": "application/x-netcdf", ".png": "image/png", ".pdf": "application/pdf",
           ".json": "application/json", ".md": "text/markdown", ".log": "text/plain", ".tsv": "text/tab-separated-values",
           ".html": "text/html", ".yaml": "application/yaml"}


# written into the crate's workflow copy: a copy holding it was made by
# `crate`, so a later crate may replace it; any other directory is left alone
MARK = ".myofiber-crate"


def _check_places(root: Path, src: Path) -> None:
    """The crate's copy must not overlap what it copies: refused when the
    root is a copied part of the workflow directory or lies inside one
    (`crate config --workflow-dir .`), or contains one (`crate .`, or a
    workflow directory inside the root); and an existing ROOT/workflow is
    replaced only if an earlier crate made it."""
    r = root.resolve()
    for rel in WORKFLOW_FILES:
        part = (src / rel).resolve()
        if not part.exists():
            continue
        if r == part or r.is_relative_to(part):
            raise io.InputError(f"{root}: is inside the workflow's {rel} (--workflow-dir {src}), which the crate "
                                "copies into the root; name the pipeline's output root")
        if part.is_relative_to(r):
            raise io.InputError(f"{root}: contains the workflow's {rel} (--workflow-dir {src}); the crate's copy "
                                f"would replace it; name the pipeline's output root")
    dst = root / COPY
    if dst.is_symlink() or (dst.exists() and not (dst.is_dir() and (dst / MARK).is_file())):
        raise io.InputError(f"{dst}: exists and was not made by myofiber crate; refusing to replace it")


def _copy_workflow(src: Path, dst: Path) -> list[Path]:
    """Copy the workflow definition to `dst` through a temp directory beside
    it, then swap it in (only an earlier crate's copy is replaced)."""
    tmp = io.temp_path(dst)
    old = dst.with_name(tmp.name + ".old")
    try:
        tmp.mkdir()
        for rel in WORKFLOW_FILES:
            s = src / rel
            if s.is_dir():
                shutil.copytree(s, tmp / rel, ignore=shutil.ignore_patterns("__pycache__", ".*"))
            elif s.is_file():
                (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(s, tmp / rel)
        (tmp / MARK).write_text("made by myofiber crate; a later crate replaces this directory\n")
        if dst.exists():
            dst.rename(old)
        tmp.rename(dst)
    finally:
        for d in (tmp, old):
            if d.exists():
                shutil.rmtree(d)
    return [f for f in sorted(dst.rglob("*")) if f.is_file() and f.name != MARK]


def _files(root: Path) -> tuple[list[Path], list[Path]]:
    """The root's files (not following directory links), and the symbolic
    links among them that leave the root (skipped: the crate would list
    data it does not hold)."""
    inside, outside = [], []
    r = root.resolve()
    for top, dirs, names in os.walk(root):
        dirs.sort()
        for d in list(dirs):  # a directory link is not followed; one that leaves the root is said
            if (Path(top) / d).is_symlink():
                dirs.remove(d)
                if not (Path(top) / d).resolve().is_relative_to(r):
                    outside.append(Path(top) / d)
        for n in sorted(names):
            f = Path(top) / n
            if f.is_symlink() and not f.resolve().is_relative_to(r):
                outside.append(f)
            elif f.is_file():
                inside.append(f)
    return inside, outside


def _netcdf_properties(path: Path, root: Path) -> tuple[dict, list[str], dict]:
    """(properties, the crate ids of its inputs, its software versions)."""
    a = dict(io.read_checked(path).attrs)
    props: dict = {"encodingFormat": FORMATS[".nc"]}
    extra = []
    for key in ("parameters_hash", "condition", "git_commit", "git_dirty", "myofiber_location"):
        if key in a:
            extra.append({"@type": "PropertyValue", "name": key, "value": str(a[key])})
    for key in ("parameter_recipe", "protocol", "seeds"):
        if key in a:
            extra.append({"@type": "PropertyValue", "name": key, "value": str(a[key])})
    if "created" in a:
        props["dateCreated"] = a["created"]
    if "title" in a:
        props["name"] = a["title"]
    if "command" in a:
        props["description"] = f"made by: {a['command']}"
    inputs = []
    try:
        listed = json.loads(a.get("inputs", "[]") or "[]")
    except json.JSONDecodeError:
        raise io.InputError(f"{path}: attribute 'inputs' is not JSON") from None
    if not isinstance(listed, list) or not all(isinstance(p, str) for p in listed):
        raise io.InputError(f"{path}: attribute 'inputs' is not a list of paths")
    for p in listed:
        q = (path.parent / p).resolve()
        if q.is_relative_to(root.resolve()):
            inputs.append(q.relative_to(root.resolve()).as_posix())
    try:
        software = json.loads(a.get("software_versions", "{}"))
    except json.JSONDecodeError:
        software = {}
    return props | {"_extra": extra}, inputs, software


def build_crate(root: str | Path, workflow_dir: str | Path = ".", name: str | None = None) -> tuple[Path, list[Path]]:
    """Make `root` (an output root of the pipeline) a Workflow Run RO-Crate:
    copy the workflow definition from `workflow_dir` into `root/workflow/`
    and write `root/ro-crate-metadata.json`; nothing else is written or
    removed (_check_places).  Returns the metadata file and the symbolic
    links skipped because they leave the root."""
    from rocrate.model.contextentity import ContextEntity
    from rocrate.rocrate import ROCrate

    root, src = Path(root), Path(workflow_dir)
    if not root.is_dir():
        raise io.InputError(f"{root}: not a directory (the pipeline's output root)")
    if not (src / "Snakefile").is_file():
        raise io.InputError(f"{src}: no Snakefile (the workflow's directory)")
    _check_places(root, src)
    out = root / METADATA
    io.check_outputs([("crate metadata", out)], size=1 << 20)
    files, skipped = _files(root)
    copied = _copy_workflow(src, root / COPY)
    crate = ROCrate()
    crate.name = name or f"myofiber pipeline run ({root.as_posix()})"
    crate.description = ("A run of the myofiber pipeline (Xu & Chen 2026 single-fibre model): every output "
                         "file, the workflow and configuration that made them, and their provenance.")
    crate.license = "https://spdx.org/licenses/BSD-3-Clause"

    wf = crate.add_workflow(root / COPY / "Snakefile", f"{COPY}/Snakefile", main=True, lang="snakemake",
                            properties={"name": "myofiber Snakemake workflow", "version": __version__})
    config_ids = []
    for f in copied:
        rel = f.relative_to(root).as_posix()
        if rel == f"{COPY}/Snakefile":
            continue
        e = crate.add_file(f, rel, properties={"encodingFormat": FORMATS.get(f.suffix, "text/plain")})
        if rel.startswith(f"{COPY}/config/"):
            config_ids.append(e)
    wf["hasPart"] = [crate.get(f.relative_to(root).as_posix()) for f in copied
                     if f.relative_to(root).as_posix() != f"{COPY}/Snakefile"]

    results, lineage, software, created = [], {}, {"myofiber": __version__}, []
    for f in files:
        rel = f.relative_to(root).as_posix()
        if (rel == METADATA or rel.startswith(f"{COPY}/") or f.name.startswith(".")
                or ".snakemake" in f.parts):
            continue
        props = {"encodingFormat": FORMATS.get(f.suffix, "application/octet-stream"), "contentSize": f.stat().st_size}
        extra = []
        if f.suffix == ".nc":
            more, inputs, sw = _netcdf_properties(f, root)
            extra = more.pop("_extra")
            props |= more
            lineage[rel] = inputs
            software |= {k: v for k, v in sw.items() if k != "myofiber_installed"}
            if "dateCreated" in more:
                created.append(more["dateCreated"])
        e = crate.add_file(f, rel, properties=props)
        if extra:
            pvs = [crate.add(ContextEntity(crate, f"#{rel}:{pv['name']}", properties=pv)) for pv in extra]
            e["additionalProperty"] = pvs
        results.append(e)
    for rel, inputs in lineage.items():
        based = [crate.get(i) for i in inputs if crate.get(i) is not None]
        if based:
            crate.get(rel)["isBasedOn"] = based

    tools = []
    for pkg, version in sorted(software.items()):
        tools.append(crate.add(ContextEntity(crate, f"#software-{pkg}", properties={
            "@type": "SoftwareApplication", "name": pkg, "softwareVersion": str(version)})))
    wf["softwareRequirements"] = tools
    props = {"@type": "CreateAction", "name": f"run of the myofiber workflow on {root.as_posix()}",
             "actionStatus": "http://schema.org/CompletedActionStatus"}
    if created:
        props |= {"startTime": min(created), "endTime": max(created)}
    action = crate.add_action(wf, "#run", object=config_ids, result=results, properties=props)
    hashes = sorted({pv["value"] for e in results for pv in (e.get("additionalProperty") or [])
                     if pv["name"] == "parameters_hash"})
    action["description"] = f"parameter sets (hashes): {', '.join(hashes) or 'none'}"
    crate.root_dataset["mentions"] = [action]
    profiles = [crate.add(ContextEntity(crate, pid, properties={
        "@type": "CreativeWork", "name": name, "version": pid.rsplit("/", 1)[-1]})) for pid, name in PROFILES.items()]
    crate.root_dataset["conformsTo"] = profiles
    # only the metadata is written (atomically): every data entity is already in place
    io.write_text(out, json.dumps(crate.metadata.generate(), indent=2))
    return out, skipped
