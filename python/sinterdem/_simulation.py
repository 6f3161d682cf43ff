"""A case's simulation stepped from Python (src/sinterdem/driver/stepper.hpp)."""

import weakref

from . import _native
from ._case import as_case

# The contact regimes of Simulation.contacts()["regime"] (src/sinterdem/contact/regimes.hpp).
REGIMES = {0: "frictional", 1: "neck", 2: "bond"}

_PARTICLE_VIEWS = ("id", "material", "position", "velocity", "angular_velocity", "force", "radius")


class Simulation:
    """The simulation of CASE (a path or a Case, with OVERRIDES), stepped by the caller through
    its stages with the time step `sinterdem run` takes, so that the state at a stage's end is the
    one the run's snapshot of that stage holds. It writes no files.

    Particle arrays (`id`, `material`, `position`, `velocity`, `angular_velocity`, `force`,
    `radius`) are read-only NumPy views of the engine's arrays, in its storage order (not the id
    order: `id` says which particle a row is). A view is valid until the next `step` or
    `run_stage`: a neighbour rebuild re-sorts the particles by swapping the arrays with scratch
    arrays, so an older view then shows other particles, or another quantity. Its memory stays
    valid as long as the Simulation lives (a view keeps it alive), so reading a stale view is never
    a crash, only wrong; take `.copy()` to keep values. `particle_stress()` and `contacts()` are
    copies: the stresses are computed on request, and a rebuild resizes the pair arrays.
    """

    def __init__(self, case, overrides=None, progress=False):
        self.case = as_case(case, overrides)
        self._stepper = _native().Stepper(self.case._data, progress)
        self._callback = None

    # --- stepping
    def step(self, n=1):
        """Takes N steps (fewer once every stage has ended); returns how many. Stages end and begin
        on the way. Ctrl-C stops after a whole step and raises KeyboardInterrupt."""
        return self._stepper.step(int(n))

    def run_stage(self, name=None):
        """Steps to the end of stage NAME (default: the current one), ending earlier stages on the
        way. A stage that has already ended is a ValueError."""
        names = self.stage_names
        if name is None:
            if self.finished:
                raise ValueError("every stage has ended")
            k = self._stepper.stage
        else:
            if name not in names:
                raise ValueError(f"no stage '{name}' (stages: {', '.join(names)})")
            k = names.index(name)
            if k < self._stepper.stage:
                raise ValueError(f"stage '{name}' has ended already (current: {self.stage or 'none, finished'})")
        self._stepper.run_to_end_of(k)

    def run(self):
        """Steps through every remaining stage."""
        if not self.finished:
            self.run_stage(self.stage_names[-1])

    @property
    def on_stage_end(self):
        """A callable f(simulation, stage_name) called at each stage's end, on the state the run's
        snapshot of that stage reads (the next stage has not begun), or None."""
        return self._callback

    @on_stage_end.setter
    def on_stage_end(self, f):
        self._callback = f
        if f is None:
            self._stepper.set_on_stage_end(None)
        else:
            names = self.stage_names
            me = weakref.ref(self)  # the engine holds the callback: no cycle through it
            self._stepper.set_on_stage_end(lambda k: f(me(), names[k]))

    # --- state
    @property
    def stage_names(self):
        return list(self._stepper.stage_names)

    @property
    def stage(self):
        """The current stage's name (None once every stage has ended)."""
        k = self._stepper.stage
        names = self.stage_names
        return names[k] if k < len(names) else None

    @property
    def finished(self):
        return self._stepper.finished

    time = property(lambda self: self._stepper.time, doc="physical process time [s]")
    steps = property(lambda self: self._stepper.steps, doc="steps taken")
    time_step = property(lambda self: self._stepper.time_step, doc="the current time step [s]")
    temperature = property(lambda self: self._stepper.temperature, doc="[K]")
    relative_density = property(lambda self: self._stepper.relative_density,
                                doc="solid volume over the RVE's volume, as history.csv")
    neighbor_builds = property(lambda self: self._stepper.neighbor_builds,
                               doc="neighbour rebuilds so far (each one invalidates the views)")

    @property
    def material_names(self):
        """The material name of each value of `material` (None for one no particle has)."""
        return list(self._stepper.material_names)

    def particle_stress(self):
        """Each particle's average stress tensor (paper Eq. 13-16, symmetrized, Pa, tension
        positive), n x 3 x 3 in storage order: a copy."""
        return self._stepper.particle_stress()

    def contacts(self):
        """The pairs that touch or are bonded, as a dict of copies: i, j (storage indices of the
        particles), id_i, id_j, regime (REGIMES), touching, neck_radius (m), force (n x 3, on i, N),
        normal_elastic (N, > 0 repulsive), normal_sintering (N, > 0 attractive)."""
        return dict(self._stepper.contacts())

    def __repr__(self):
        return (f"Simulation({self.case.path!r}: stage {self.stage}, t = {self.time:.6g} s, "
                f"{self.steps} steps)")


def _view(name):
    return property(lambda self: self._stepper.view(name),
                    doc=f"read-only view of the particles' {name.replace('_', ' ')} (storage order)")


for _name in _PARTICLE_VIEWS:
    setattr(Simulation, _name, _view(_name))
