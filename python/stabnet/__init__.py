"""stabnet client for Python: take the plant role or a stabilizer role in a
stabnet co-simulation run, with nothing but the standard library.

A thin layer over the C API (include/stabnet/stabnet_client.h) through
ctypes. Import it by putting this repository's ``python/`` directory on
``PYTHONPATH``; it loads the shared library from ``STABNET_CLIENT_LIBRARY``
(a path) if set, else ``libstabnet_client.so.0`` from the loader's search
path, else from ``build/capi/`` of this repository.

Every call that fails raises :class:`StabnetError`, which carries the C
status (``code``, ``status_name``) and the library's message naming what
failed. Outcomes that are not failures are return values: a wait that timed
out returns ``None``, the end of a run returns :data:`RUN_ENDED`.

An outside plant (docs/INTEGRATION.md has the whole example)::

    import stabnet
    with stabnet.Participant(domain=0, partition="lab1", local_only=True) as p:
        plant = p.plant("my-plant", kind="my-smib")
        run = plant.wait_run(timeout_s=60)          # a controller's PREPARE
        h = run.exchange_step_s
        plant.start(timeout_s=30)                   # READY, START, peers matched
        for k in range(n_steps):
            u = plant.exchange(state_of_step(k), timeout_s=10)
            advance_over_step(u)
        plant.finish(final_state, outcome="stable")

An outside stabilizer::

    stab = p.stabilizer("my-pss", kind="none")
    run = stab.wait_run(timeout_s=60)
    stab.accept(timeout_s=10)
    while True:
        s = stab.next_state(timeout_s=10)
        if s is stabnet.RUN_ENDED: break
        stab.answer(s.step, my_law(s))
    stab.finish()

Thread-safety is the C API's: one object is used from one thread at a time
(a second thread gets ``STABNET_E_BUSY``); different objects may be used
from different threads.
"""

import ctypes
import ctypes.util
import os

__all__ = [
    "StabnetError", "PlantState", "RunInfo", "Participant", "Plant", "Stabilizer",
    "scenario_number", "scenario_string", "version", "library_path", "RUN_ENDED",
    "OK", "TIMEOUT", "E_INVALID_ARGUMENT", "E_BAD_HANDLE", "E_STATE", "E_DDS", "E_BUSY",
    "E_NOT_FOUND", "E_CALLBACK", "E_VERSION", "E_INTERNAL",
]

# Status codes of stabnet_client.h.
OK = 0
TIMEOUT = 1
_RUN_ENDED = 2
E_INVALID_ARGUMENT = -1
E_BAD_HANDLE = -2
E_STATE = -3
E_DDS = -4
E_BUSY = -5
E_NOT_FOUND = -6
E_CALLBACK = -7
E_VERSION = -8
E_INTERNAL = -99


class _RunEnded:
    """The value next_state() returns once the run is over."""

    def __repr__(self):
        return "stabnet.RUN_ENDED"

    def __bool__(self):
        return False


RUN_ENDED = _RunEnded()


def _load():
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = []
    env = os.environ.get("STABNET_CLIENT_LIBRARY")
    if env:
        candidates.append(env)
    else:
        candidates.append("libstabnet_client.so.0")
        found = ctypes.util.find_library("stabnet_client")
        if found:
            candidates.append(found)
        candidates.append(os.path.join(here, "..", "..", "build", "capi", "libstabnet_client.so.0"))
    errors = []
    for c in candidates:
        try:
            return ctypes.CDLL(c), c
        except OSError as e:
            errors.append("%s: %s" % (c, e))
    raise ImportError("stabnet: cannot load the stabnet client library (set STABNET_CLIENT_LIBRARY to its path): "
                      + "; ".join(errors))


_lib, library_path = _load()


class PlantState(ctypes.Structure):
    """One plant state (stabnet_plant_state): per unit, radians, seconds."""

    _fields_ = [
        ("step", ctypes.c_int64),
        ("time_s", ctypes.c_double),
        ("omega_pu", ctypes.c_double),
        ("dw_pu", ctypes.c_double),
        ("delta_rad", ctypes.c_double),
        ("pe_pu", ctypes.c_double),
        ("qe_pu", ctypes.c_double),
        ("vt_pu", ctypes.c_double),
        ("efd_pu", ctypes.c_double),
        ("ifd_pu", ctypes.c_double),
        ("pm_pu", ctypes.c_double),
        ("te_pu", ctypes.c_double),
        ("upss_pu", ctypes.c_double),
        ("final_step", ctypes.c_int32),
    ]

    def __repr__(self):
        return "PlantState(%s)" % ", ".join("%s=%r" % (n, getattr(self, n)) for n, _ in self._fields_)


class RunInfo(ctypes.Structure):
    """A run as its PREPARE gave it (stabnet_run_info); ``scenario`` is added
    by wait_run: the scenario's YAML text."""

    _fields_ = [
        ("_run_id", ctypes.c_char * 65),
        ("_plant_id", ctypes.c_char * 65),
        ("exchange_step_s", ctypes.c_double),
        ("computation_delay_steps", ctypes.c_int64),
        ("stabilizer_count", ctypes.c_int64),
        ("scenario_size", ctypes.c_int64),
    ]

    @property
    def run_id(self):
        return self._run_id.decode()

    @property
    def plant_id(self):
        return self._plant_id.decode()


_CONTROL_LAW = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(PlantState), ctypes.POINTER(ctypes.c_double))


def _proto(name, restype, *argtypes):
    f = getattr(_lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


_c = ctypes
_P = _c.c_void_p
_version = _proto("stabnet_version", _c.c_char_p)
_last_error = _proto("stabnet_last_error", _c.c_char_p)
_status_name = _proto("stabnet_status_name", _c.c_char_p, _c.c_int)
_participant_open = _proto("stabnet_participant_open", _c.c_int, _c.c_int, _c.c_char_p, _c.c_int, _c.c_char_p,
                           _c.c_char_p, _c.POINTER(_P))
_participant_qos_file = _proto("stabnet_participant_qos_file", _c.c_int, _P, _c.POINTER(_c.c_char_p))
_participant_close = _proto("stabnet_participant_close", _c.c_int, _P)
_plant_create = _proto("stabnet_plant_create", _c.c_int, _P, _c.c_char_p, _c.c_char_p, _c.POINTER(_P))
_plant_close = _proto("stabnet_plant_close", _c.c_int, _P)
_plant_wait_run = _proto("stabnet_plant_wait_run", _c.c_int, _P, _c.c_double, _c.POINTER(RunInfo))
_plant_scenario = _proto("stabnet_plant_scenario", _c.c_int, _P, _c.POINTER(_c.c_char_p))
_plant_refuse = _proto("stabnet_plant_refuse", _c.c_int, _P, _c.c_char_p)
_plant_start = _proto("stabnet_plant_start", _c.c_int, _P, _c.c_double)
_plant_publish_state = _proto("stabnet_plant_publish_state", _c.c_int, _P, _c.POINTER(PlantState))
_plant_poll_output = _proto("stabnet_plant_poll_output", _c.c_int, _P, _c.POINTER(_c.c_double))
_plant_wait_output = _proto("stabnet_plant_wait_output", _c.c_int, _P, _c.c_double, _c.POINTER(_c.c_double))
_plant_exchange = _proto("stabnet_plant_exchange", _c.c_int, _P, _c.POINTER(PlantState), _c.c_double,
                         _c.POINTER(_c.c_double))
_plant_finish = _proto("stabnet_plant_finish", _c.c_int, _P, _c.POINTER(PlantState), _c.c_char_p, _c.c_char_p)
_stab_create = _proto("stabnet_stabilizer_create", _c.c_int, _P, _c.c_char_p, _c.c_char_p, _c.POINTER(_P))
_stab_close = _proto("stabnet_stabilizer_close", _c.c_int, _P)
_stab_wait_run = _proto("stabnet_stabilizer_wait_run", _c.c_int, _P, _c.c_double, _c.POINTER(RunInfo))
_stab_scenario = _proto("stabnet_stabilizer_scenario", _c.c_int, _P, _c.POINTER(_c.c_char_p))
_stab_accept = _proto("stabnet_stabilizer_accept", _c.c_int, _P, _c.c_double)
_stab_refuse = _proto("stabnet_stabilizer_refuse", _c.c_int, _P, _c.c_char_p)
_stab_next_state = _proto("stabnet_stabilizer_next_state", _c.c_int, _P, _c.c_double, _c.POINTER(PlantState))
_stab_answer = _proto("stabnet_stabilizer_answer", _c.c_int, _P, _c.c_int64, _c.c_double)
_stab_serve = _proto("stabnet_stabilizer_serve", _c.c_int, _P, _CONTROL_LAW, _c.c_void_p, _c.c_double)
_stab_finish = _proto("stabnet_stabilizer_finish", _c.c_int, _P)
_scenario_number = _proto("stabnet_scenario_number", _c.c_int, _c.c_char_p, _c.c_char_p, _c.POINTER(_c.c_double))
_scenario_string = _proto("stabnet_scenario_string", _c.c_int, _c.c_char_p, _c.c_char_p, _c.POINTER(_c.c_char_p))


class StabnetError(RuntimeError):
    """A failed C call: ``code`` (negative status), ``status_name`` and the
    library's message, which names the function and what failed."""

    def __init__(self, code, message):
        self.code = code
        self.status_name = _status_name(code).decode()
        self.message = message
        super().__init__("%s (%s)" % (message, self.status_name))


def _check(rc):
    """Raises for an error status; returns the status otherwise."""
    if rc < 0:
        raise StabnetError(rc, _last_error().decode(errors="replace"))
    return rc


def _b(text):
    return None if text is None else text.encode()


def version():
    """The C library's version, e.g. "0.3.0"."""
    return _version().decode()


def last_message():
    """The library's note on the last call of this thread (why a wait timed
    out, how a run ended)."""
    return _last_error().decode(errors="replace")


def scenario_number(yaml_text, path):
    """A number from a scenario's YAML text: path "simulation.t_end",
    "cosim.stabilizer.K", "events.0.t". Raises StabnetError (E_NOT_FOUND if
    the key is missing)."""
    out = ctypes.c_double()
    _check(_scenario_number(_b(yaml_text), _b(path), ctypes.byref(out)))
    return out.value


def scenario_string(yaml_text, path, default=None):
    """A scalar from a scenario's YAML text as a string; `default` if the key
    is missing (when given), else StabnetError."""
    out = ctypes.c_char_p()
    rc = _scenario_string(_b(yaml_text), _b(path), ctypes.byref(out))
    if rc == E_NOT_FOUND and default is not None:
        return default
    _check(rc)
    return out.value.decode()


class _Handle:
    _close = None

    def __init__(self):
        self._h = ctypes.c_void_p()

    def close(self):
        """Closes the handle (idempotent)."""
        if self._h and self._h.value:
            h, self._h = self._h, ctypes.c_void_p()
            _check(type(self)._close(h))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class Participant(_Handle):
    """A DDS participant on a domain and partition (stabnet_participant_open).

    local_only: this host only (shared memory and UDP on 127.0.0.1), as
    stabnet's ``--local``. qos_file: None for the default search
    (FASTRTPS_DEFAULT_PROFILES_FILE, stabnet_qos.xml beside the library, the
    source tree's). Close its plants and stabilizers before it (``with``
    blocks in that order do it)."""

    _close = staticmethod(_participant_close)

    def __init__(self, domain=0, partition="stabnet", local_only=False, qos_file=None, name="stabnet-python"):
        super().__init__()
        self._roles = []
        _check(_participant_open(int(domain), _b(partition), 1 if local_only else 0, _b(qos_file), _b(name),
                                 ctypes.byref(self._h)))

    @property
    def qos_file(self):
        out = ctypes.c_char_p()
        _check(_participant_qos_file(self._h, ctypes.byref(out)))
        return out.value.decode()

    def plant(self, plant_id, kind="python"):
        """Takes the plant role under plant_id (announced IDLE)."""
        r = Plant(self, plant_id, kind)
        self._roles.append(r)
        return r

    def stabilizer(self, stabilizer_id, kind):
        """Takes a stabilizer role of `kind` under stabilizer_id (announced IDLE)."""
        r = Stabilizer(self, stabilizer_id, kind)
        self._roles.append(r)
        return r

    def close(self):
        """Closes its roles, then the participant."""
        for r in self._roles:
            r.close()
        self._roles = []
        super().close()


def _run_info(getter, h, info):
    text = ctypes.c_char_p()
    _check(getter(h, ctypes.byref(text)))
    info.scenario = text.value.decode()
    return info


class Plant(_Handle):
    """The plant role (the time master). Per run: wait_run, start, then per
    step exchange() (or publish_state + poll_output), then finish."""

    _close = staticmethod(_plant_close)

    def __init__(self, participant, plant_id, kind):
        super().__init__()
        _check(_plant_create(participant._h, _b(plant_id), _b(kind), ctypes.byref(self._h)))

    def wait_run(self, timeout_s):
        """A controller's PREPARE for this plant: a RunInfo with ``scenario``
        (YAML text), or None if none came within timeout_s."""
        info = RunInfo()
        if _check(_plant_wait_run(self._h, float(timeout_s), ctypes.byref(info))) == TIMEOUT:
            return None
        return _run_info(_plant_scenario, self._h, info)

    def refuse(self, reason):
        """The prepared run cannot be served: IDLE with the reason, aborted result."""
        _check(_plant_refuse(self._h, _b(reason)))

    def start(self, timeout_s):
        """READY, the controller's START, every stabilizer matched: True.
        False if it timed out or was stopped (the run is then aborted;
        last_message() says why)."""
        return _check(_plant_start(self._h, float(timeout_s))) == OK

    def publish_state(self, state):
        """Publishes state k (k = 0, then the last + 1). Does not block."""
        _check(_plant_publish_state(self._h, ctypes.byref(state)))

    def poll_output(self):
        """u(k) for the state last published if every answer is in, else None."""
        u = ctypes.c_double()
        return u.value if _check(_plant_poll_output(self._h, ctypes.byref(u))) == OK else None

    def wait_output(self, timeout_s):
        """u(k), waiting up to timeout_s (the state is sent again every 20 ms
        while an answer is missing); None on timeout."""
        u = ctypes.c_double()
        return u.value if _check(_plant_wait_output(self._h, float(timeout_s), ctypes.byref(u))) == OK else None

    def exchange(self, state, timeout_s):
        """publish_state + wait_output: u(k), or None on timeout."""
        u = ctypes.c_double()
        rc = _check(_plant_exchange(self._h, ctypes.byref(state), float(timeout_s), ctypes.byref(u)))
        return u.value if rc == OK else None

    def finish(self, final_state, outcome="stable", reason=""):
        """The final state (its step and final flag set by the library), the
        record, the result; then IDLE."""
        _check(_plant_finish(self._h, ctypes.byref(final_state), _b(outcome), _b(reason)))


class Stabilizer(_Handle):
    """A stabilizer role. Per run: wait_run, accept, next_state/answer until
    RUN_ENDED (or serve(law)), finish."""

    _close = staticmethod(_stab_close)

    def __init__(self, participant, stabilizer_id, kind):
        super().__init__()
        _check(_stab_create(participant._h, _b(stabilizer_id), _b(kind), ctypes.byref(self._h)))

    def wait_run(self, timeout_s):
        """A PREPARE naming this stabilizer: a RunInfo with ``scenario``, or None."""
        info = RunInfo()
        if _check(_stab_wait_run(self._h, float(timeout_s), ctypes.byref(info))) == TIMEOUT:
            return None
        return _run_info(_stab_scenario, self._h, info)

    def accept(self, timeout_s):
        """READY once the plant is matched: True; False if none matched in time."""
        return _check(_stab_accept(self._h, float(timeout_s))) == OK

    def refuse(self, reason):
        _check(_stab_refuse(self._h, _b(reason)))

    def next_state(self, timeout_s):
        """The next state to answer (a PlantState), None on timeout, or
        RUN_ENDED. Repeated states are answered inside, never returned."""
        s = PlantState()
        rc = _check(_stab_next_state(self._h, float(timeout_s), ctypes.byref(s)))
        if rc == TIMEOUT:
            return None
        if rc == _RUN_ENDED:
            return RUN_ENDED
        return s

    def answer(self, step, upss_pu):
        """u(k) for the state last returned."""
        _check(_stab_answer(self._h, int(step), float(upss_pu)))

    def serve(self, law, timeout_s):
        """Answers every state with law(state) -> u until the run ends, then
        finishes it: True; False if no state came for timeout_s. An exception
        in law stops the loop and is raised again here."""
        raised = []

        def trampoline(_user, state, u):
            try:
                u[0] = float(law(state.contents))
                return 0
            except BaseException as e:  # handed back to the caller below, never across C
                raised.append(e)
                return 1

        cb = _CONTROL_LAW(trampoline)
        rc = _stab_serve(self._h, cb, None, float(timeout_s))
        if raised:
            raise raised[0]
        return _check(rc) == OK

    def finish(self):
        """After the run ended: IDLE with the run id."""
        _check(_stab_finish(self._h))
