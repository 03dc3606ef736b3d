#!/usr/bin/python3
"""Every scenario's resolved YAML is valid YAML with each key once, and re-runnable.

For the embedded default and every scenario file under scenarios/ (sweep files excepted: they
are not scenarios), `ibvs resolve` must print a document that
  - a YAML loader that rejects duplicate mapping keys accepts (YAML forbids duplicate keys;
    PyYAML's default loader silently keeps the last one, so a script would lose the first block);
  - resolves again to the same text (the resolved scenario is a fixed point: nothing is lost or
    re-ordered when a run's scenario.yaml is run again).
Usage: test_resolved_yaml.py IBVS SCENARIOS_DIR WORK_DIR
"""
import os
import subprocess
import sys

import yaml


class UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that raises on a key given twice in one mapping."""


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key '{key}'", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep)


UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def resolve(ibvs, path=None):
    cmd = [ibvs, "resolve"] + ([path] if path else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def main():
    ibvs, scenarios, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    files = [None]
    for d, subdirs, names in os.walk(scenarios):
        subdirs[:] = sorted(s for s in subdirs if s != "sweeps")
        files += [os.path.join(d, n) for n in sorted(names) if n.endswith(".yaml")]
    failures = []
    for f in files:
        label = f or "<embedded default>"
        try:
            text = resolve(ibvs, f)
            tree = yaml.load(text, Loader=UniqueKeyLoader)
            for section, width in (("camera", "width"), ("controller", "type")):
                if width not in tree.get(section, {}):
                    raise RuntimeError(f"'{section}.{width}' missing from the parsed tree")
            again_path = os.path.join(work, (os.path.relpath(f, scenarios) if f else "default")
                                      .replace(os.sep, "_"))
            with open(again_path, "w") as out:
                out.write(text)
            again = resolve(ibvs, again_path)
            if again != text:
                raise RuntimeError("resolving the resolved scenario changed it")
        except Exception as e:  # report every file, not only the first
            failures.append(f"{label}: {e}")
    print(f"{len(files)} scenarios resolved, {len(failures)} failures")
    for msg in failures:
        print("FAIL:", msg)
    return 1 if failures or len(files) < 30 else 0


if __name__ == "__main__":
    sys.exit(main())
