"""Controllers for the flexsym models: data, design, closed loop, tuning and C export.

Modules (one job each):

- :mod:`.controllers` — controller data: presets and strict-key TOML files (``presets/``)
- :mod:`.plant` — the linear plant at fixed parameters (rigid inertia, first mode, hub/tip; a regulator's cut plant and rate-loop residues)
- :mod:`.lqg` — LQR/Kalman design, Newton–Kleinman
- :mod:`.design` — preset gains, realization as CasADi functions of the gains, Tustin
- :mod:`.realization` — the discrete controller step shared by simulation, tuning and C
- :mod:`.closed_loop` — sampled closed loop, poles, damping, loop frequency response, margins
- :mod:`.simulation` — reference profiles, ZOH and cvodes closed-loop simulation
- :mod:`.requirements` — what a shippable loop meets (margins, damping, decay), gain bounds
- :mod:`.constraints` — those requirements as CasADi constraints of the gains
- :mod:`.tuning` — IPOPT tuning on the exact sampled closed loop (:mod:`.progress`: its progress lines)
- :mod:`.export` — C99 controller/plant/harness export (Jinja, imported on use)
- :mod:`.output` — summaries, plots and the tuned TOML
- :mod:`.cli` — the ``closed-loop``, ``tune`` and ``export-c`` verbs (``_args``: their values)

Only the Model API is used (``output_kind``, ``state_space``, ``unit_of``, ...): no
configuration object and no derivation code is touched.
"""
from .controllers import (ANTI_WINDUP, DEFAULT_TS, GAINS, KINDS, NONNEGATIVE, OPTIONS, PRESETS,
                          CONTROLLER_DIR, Controller, check_identifier, controller_from_dict,
                          load_controller)
from .plant import Plant, make_plant
from .realization import Realization
from .lqg import (_process_noise, _weights_lqg, defaults, design_lqg, kleinman,
                  kleinman_numeric)
from .closed_loop import (ClosedLoop, closed_loop, closed_loop_continuous,
                          flexible_damping, ise, loop_response, margins, poles_json)
from .design import Design, design, tustin
from .simulation import Trajectory, simulate, simulate_discrete, slew
from .requirements import Requirements, assess, back_off, gain_bounds
from .output import summary

__all__ = [n for n in dir() if not n.startswith("__")]
