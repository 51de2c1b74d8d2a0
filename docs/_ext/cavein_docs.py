"""Sphinx helpers for cavein's documentation (no network at build time).

- ``.. cavein-config-reference::`` writes the table ``cavein config`` prints, from the key
  declarations themselves (:func:`cavein.coupling.cli.config_rows`), one table per section;
  the reference cannot drift from the code.
- ``:doc:`` links of the LAMMPS style pages (``plugin/doc/*.rst``) that name a page of LAMMPS's
  own manual (``:doc:`fix <fix>```) point to docs.lammps.org, as they do inside LAMMPS's manual.
- The pages' ``.. code-block:: LAMMPS`` blocks are shown as plain text (Pygments has no
  LAMMPS lexer).
- The API reference is written at each build from the installed package's modules
  (``api/generated/``, one page per subpackage, autodoc of every module): a new module gets
  its page without anyone listing it.
"""
from __future__ import annotations

import importlib
import pathlib
import pkgutil

from docutils import nodes
from docutils.parsers.rst import Directive
from pygments.lexers.special import TextLexer

LAMMPS_MANUAL = "https://docs.lammps.org/{}.html"


def _section(key: str) -> str:
    parts = key.split(".")
    return ".".join(parts[:2]) if parts[0] in ("strata", "ring") else parts[0]


class ConfigReference(Directive):
    has_content = False

    def run(self):
        from cavein.coupling.cli import config_rows
        from cavein.coupling.config.study import StudyConfig

        rows = config_rows(StudyConfig())
        sections: dict[str, list[dict[str, str]]] = {}
        for row in rows:
            sections.setdefault(_section(row["key"]), []).append(row)
        out = [nodes.paragraph(text=f"{len(rows)} keys in {len(sections)} tables, as the command cavein config prints them "
                                    "(generated from the key declarations when this page was built).")]
        for name, members in sections.items():
            section = nodes.section(ids=[f"config-{name.replace('.', '-')}"])
            section += nodes.title(text=f"[{name}]")
            section += _table(["key", "unit", "default", "allowed"],
                              [[r["key"].removeprefix(name + "."), r["unit"], r["default"], r["allowed"]]
                               for r in members])
            out.append(section)
        return out


def _table(header: list[str], body: list[list[str]]) -> nodes.table:
    """A docutils table; the first column (the key) as literal text."""
    group = nodes.tgroup(cols=len(header))
    group += [nodes.colspec(colwidth=1) for _ in header]

    def row(cells: list[str], key_literal: bool) -> nodes.row:
        out = nodes.row()
        for k, cell in enumerate(cells):
            text = nodes.literal(text=cell) if key_literal and k == 0 else nodes.Text(cell)
            out += nodes.entry("", nodes.paragraph("", "", text))
        return out

    group += nodes.thead("", row(header, key_literal=False))
    group += nodes.tbody("", *(row(cells, key_literal=True) for cells in body))
    return nodes.table("", group)


def _lammps_manual_link(app, env, node, contnode):
    """A ``:doc:`` target that is no page of this site is a page of LAMMPS's manual."""
    if node.get("reftype") != "doc" or not node.get("refdoc", "").startswith("lammps/"):
        return None
    target = node["reftarget"]
    if f"lammps/{target}" in env.found_docs:
        return None
    reference = nodes.reference("", "", internal=False, refuri=LAMMPS_MANUAL.format(target))
    reference += contnode
    return reference


#: Modules that are scripts, not importable modules (run as a child process by path).
NOT_MODULES = {"cavein.coupling.engines.liggghts_worker"}


def _api_pages(app) -> None:
    """Write ``api/generated/<package>.rst``: the package and every module in it."""
    import cavein

    out = pathlib.Path(app.srcdir) / "api" / "generated"
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[str, list[str]] = {"cavein": ["cavein"]}
    for parent in ("cavein.coupling", "cavein.structural"):
        groups[parent] = [parent]
    for name in ("coupling", "structural"):
        package = importlib.import_module(f"cavein.{name}")
        for info in pkgutil.walk_packages(package.__path__, prefix=f"cavein.{name}."):
            if info.name in NOT_MODULES:
                continue
            parts = info.name.split(".")
            if name == "coupling" and len(parts) == 3 and info.ispkg:
                groups.setdefault(info.name, [info.name])  # a subpackage has a page of its own
                continue
            group = ".".join(parts[:3]) if name == "coupling" and len(parts) > 3 else f"cavein.{name}"
            groups.setdefault(group, [group])
            if info.name not in groups[group]:
                groups[group].append(info.name)
    groups["cavein"] += [f"cavein.{info.name}" for info in pkgutil.iter_modules([str(pathlib.Path(cavein.__file__).parent)])
                         if not info.name.startswith("_") and f"cavein.{info.name}" not in groups]
    written = set()
    for group, modules in groups.items():
        title = f"``{group}``"
        lines = [title, "=" * len(title), ""]
        for module in modules:
            if module != group:
                lines += [f"``{module}``", "-" * (len(module) + 4), ""]
            lines.append(f".. automodule:: {module}")
            if hasattr(importlib.import_module(module), "__path__"):
                # A package: its docstring here; what it re-exports is documented where it is defined.
                lines.append("   :no-members:")
            lines.append("")
        path = out / f"{group}.rst"
        text = "\n".join(lines)
        if not path.is_file() or path.read_text() != text:  # unchanged pages keep their time stamp
            path.write_text(text)
        written.add(path.name)
    for stale in out.glob("*.rst"):
        if stale.name not in written:
            stale.unlink()


def _skip_foreign(app, what, name, obj, skip, options):
    """Leave out what a module imported from elsewhere (scipy's cKDTree, say)."""
    module = getattr(obj, "__module__", None)
    if what == "module" and isinstance(module, str) and not module.startswith("cavein"):
        return True
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_foreign)
    app.connect("builder-inited", _api_pages)
    app.add_directive("cavein-config-reference", ConfigReference)
    app.connect("missing-reference", _lammps_manual_link)
    app.add_lexer("LAMMPS", TextLexer)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
