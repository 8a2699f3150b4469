#!/usr/bin/env python3
"""Unused dev-dependencies: cargo machete reads only [dependencies], so this lists every
[dev-dependencies] entry of a workspace member that no test, bench, example or source file
names as a path (`name::`, `use name`, `extern crate name`). Exits 1 when it finds one."""

import pathlib
import re
import sys
import tomllib

root = pathlib.Path(__file__).resolve().parent.parent
members = tomllib.loads((root / "Cargo.toml").read_text())["workspace"]["members"]
unused = []
for member in members:
    crate = root / member
    manifest = tomllib.loads((crate / "Cargo.toml").read_text())
    sources = [
        p.read_text()
        for sub in ("src", "tests", "benches", "examples")
        for p in (crate / sub).rglob("*.rs")
    ]
    for dep in manifest.get("dev-dependencies", {}):
        name = re.escape(dep.replace("-", "_"))
        used = re.compile(rf"\b{name}::|\buse {name}\b|\bextern crate {name}\b")
        if not any(used.search(text) for text in sources):
            unused.append(f"{member}/Cargo.toml: dev-dependency {dep} is not used")
print("\n".join(unused) or "no unused dev-dependencies")
sys.exit(1 if unused else 0)
