"""Model mismatch in closed loop: the plant file's `simulation.plant:` (docs/design.md,
Disturbance estimator): the simulated plant's parameters and extra terms, and how its
state is measured (an encoder's quantiser, a velocity by finite differences, delayed).

The simulated plant is a plant file of its own, written from the controller's: the
parameters replaced, the extra terms added to their state equations, without the
disturbance model (the true plant has no estimate in it). It is stepped by the double
reference as every simulation plant is.
"""
from __future__ import annotations

import copy
import hashlib
import math
from collections import deque
from pathlib import Path
from typing import Optional

import numpy as np
import yaml

from mptsc_gen.files import write_atomically

from .paths import HOST_TESTS

CACHE = HOST_TESTS / ".mismatch"


def raw_plant(plant) -> dict:
    return yaml.safe_load(Path(plant).read_text(encoding="utf-8"))


def true_plant_data(raw: dict) -> dict:
    """The simulated plant of `raw`: simulation.plant applied, no disturbance model."""
    data = copy.deepcopy(raw)
    sim = data.get("simulation") or {}
    knobs = sim.pop("plant", None) or {}
    data.pop("disturbance", None)
    params = data.setdefault("parameters", {}) or {}
    for name, value in (knobs.get("parameters") or {}).items():
        if isinstance(params.get(name), dict):
            params[name]["value"] = value
        else:
            params[name] = value
    data["parameters"] = params
    for state, term in (knobs.get("extra") or {}).items():
        data["dynamics"][state] = f"({data['dynamics'][state]}) + ({term})"
    data["name"] = f"{data['name']}_true"
    return data


def _cached(data: dict) -> Path:
    """A plant file written once into the mismatch cache, named by its content."""
    text = yaml.safe_dump(data, sort_keys=False)
    CACHE.mkdir(exist_ok=True)
    path = CACHE / f"{data['name']}_{hashlib.sha256(text.encode()).hexdigest()[:12]}.yaml"
    write_atomically(path, text)
    return path


def true_plant_file(plant) -> Path:
    """The simulated plant as a file of its own (cached by content)."""
    data = true_plant_data(raw_plant(plant))
    return _cached(data)


class Measurement:
    """x_true -> what the controller is given: quantised states, velocities as finite
    differences of a quantised state over dt, delayed by whole samples."""

    def __init__(self, raw: dict, state_names, dt: float):
        knobs = ((raw.get("simulation") or {}).get("plant") or {})
        self.names = list(state_names)
        self.dt = dt
        self.quantum = {self.names.index(k): float(q) for k, q in (knobs.get("quantise") or {}).items()}
        self.velocity = {self.names.index(k): (self.names.index(v["of"]), int(v.get("delay", 0)))
                         for k, v in (knobs.get("velocity") or {}).items()}
        self.reset(None)

    @property
    def active(self) -> bool:
        return bool(self.quantum or self.velocity)

    def quantise(self, k: int, v: float) -> float:
        q = self.quantum.get(k)
        return v if q is None else q * math.floor(v / q + 0.5)

    def reset(self, x0) -> None:
        self.last = {}
        self.queue = {k: deque() for k in self.velocity}
        if x0 is not None:
            for k, (of, delay) in self.velocity.items():
                self.last[k] = self.quantise(of, x0[of])
                self.queue[k].extend([float(x0[k])] * delay)

    def __call__(self, x) -> list:
        out = [self.quantise(k, float(v)) for k, v in enumerate(x)]
        for k, (of, delay) in self.velocity.items():
            pos = self.quantise(of, float(x[of]))
            self.queue[k].append((pos - self.last.get(k, pos)) / self.dt)
            self.last[k] = pos
            out[k] = self.queue[k].popleft() if len(self.queue[k]) > delay else self.queue[k][0]
        return out


def has_mismatch(plant) -> bool:
    return bool(((raw_plant(plant).get("simulation") or {}).get("plant")))


def measurement_of(plant, spec) -> Optional[Measurement]:
    m = Measurement(raw_plant(plant), [s.name for s in spec.states], spec.sample_time)
    return m if m.active else None


def settled_errors(loop, spec, state: int = 0, window: float = 0.5) -> np.ndarray:
    """|x - r| of one state over the last `window` seconds before each reference change
    and the end: the steady-state error after each step (max over the window)."""
    times = [t for t, _ in spec.simulation.reference][1:] + [spec.simulation.duration]
    out = []
    for t_end in times:
        k1 = int(round(t_end / spec.sample_time))
        k0 = max(0, k1 - int(round(window / spec.sample_time)))
        err = np.abs(loop.x[k0 + 1:k1 + 1, state] - loop.r[k0:k1, state])
        out.append(float(np.max(err)))
    return np.array(out)


def without_disturbance(plant) -> Path:
    """The same plant file without its disturbance model (the controller that settles
    with an offset), beside the mismatch cache."""
    data = raw_plant(plant)
    data.pop("disturbance", None)
    data["name"] = f"{data['name']}_nodist"
    return _cached(data)


def with_disturbance(plant, block: dict, suffix: str = "d") -> Path:
    """The same plant file with the disturbance model `block` (an example that has none,
    for the tests that need one more estimator shape), beside the mismatch cache."""
    data = raw_plant(plant)
    data["disturbance"] = dict(block)
    data["name"] = f"{data['name']}{suffix}"
    return _cached(data)


def nominal(plant) -> Path:
    """The same plant file simulated without mismatch (simulation.plant dropped)."""
    data = raw_plant(plant)
    (data.get("simulation") or {}).pop("plant", None)
    data["name"] = f"{data['name']}_nominal"
    return _cached(data)


def closed_loop(plant, controller, measure_of=None):
    """The closed loop of `controller` (harness.scenario.Controller) built from `plant`,
    simulated against the mismatch of `measure_of` (default: `plant` itself)."""
    from . import scenario, simulate
    source = plant if measure_of is None else measure_of
    ctl = scenario.build(plant, controller) if not hasattr(controller, "step") else controller
    ref = scenario.plant_of(source)
    return simulate.run(ctl, ctl.spec, ref.plant_step, measure=measurement_of(source, ctl.spec))
