"""A study's finished runs, kept next to its output until the output is written (--resume),
and the digest of the plan they were flown from. The output itself is a fly file
(results/fly.py).
"""

import json
import pickle
from pathlib import Path


def digest(path):
    """SHA-256 of a file's bytes (a resumed study must fly the same plan)."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class RunParts:
    """The finished runs of a study kept next to its output (``<output>.parts/``) until the
    output is written, so that an interrupted study resumes with them (--resume). Each run is
    a file of its own, written atomically; ``manifest.json`` holds what the runs depend on
    (plan, scenario, seed, controllers), and a resume with anything else is refused."""

    def __init__(self, output, manifest):
        self.folder = Path(output).with_name(Path(output).name + ".parts")
        self.manifest = manifest

    def open(self, resume):
        """{run: {controller: RunResult}} kept from before (resume), else {} (old parts
        removed)."""
        from supercav_cli.errors import ConfigError
        from supercav_cli.io.files import atomic_output

        found = self.folder / "manifest.json"
        if resume and found.exists():
            old = json.loads(found.read_text())
            if old != self.manifest:
                changed = sorted(k for k in set(old) | set(self.manifest)
                                 if old.get(k) != self.manifest.get(k))
                raise ConfigError(f"{self.folder}: its runs were flown with another "
                                  f"{', '.join(changed)}; --resume needs the same plan, "
                                  f"scenario, seed and controllers (or remove the folder)")
            return self._load()
        self.remove()
        self.folder.mkdir(parents=True, exist_ok=True)
        with atomic_output(found, overwrite=True) as fh:
            fh.write(json.dumps(self.manifest, sort_keys=True).encode())
        return {}

    def _load(self):
        out = {}
        for path in sorted(self.folder.glob("run_*.pkl")):
            with open(path, "rb") as fh:
                out[int(path.stem.split("_")[1])] = pickle.load(fh)
        return out

    def save(self, k, result):
        from supercav_cli.io.files import atomic_output

        with atomic_output(self.folder / f"run_{k:06d}.pkl", overwrite=True) as fh:
            pickle.dump(result, fh, protocol=pickle.HIGHEST_PROTOCOL)

    def remove(self):
        if self.folder.exists():
            for path in self.folder.iterdir():
                if path.name == "manifest.json" or path.name.startswith("run_"):
                    path.unlink()
            try:
                self.folder.rmdir()
            except OSError:
                pass

