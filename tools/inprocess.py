"""Closed loop of one app and its plant in this process, without a bus: for tests and benchmarks.

Each tick runs the lockstep protocol's order (sensor frames of tick k, the app's rate groups
for tick k, its actuator frames, the plant's step over tick k) with every frame encoded by the
sender's codec and decoded by the receiver's, E2E fields included, so the app sees exactly
the integers it would see over CAN. What is left out is only the transport (and the TICK /
ACK frames, which carry no control data). Faults are the plant node's: the same
:class:`plant_sim.faults.FrameFaults` alters, holds back, duplicates or adds the plant's frames
and the commands it receives, and a frame the fsw's codec drops as corrupt or malformed is
reported to ``app.on_corrupt`` as :class:`fsw.node.FswNode` does. ``app.use_chain(...)``-style swaps can be made on
the returned app before :meth:`InProcessRun.run`.

``digest_fsw`` and ``digest_plant`` are fed exactly as the nodes of a bus run feed theirs (see
:mod:`interfaces.can.digest`), so an in-process run and a two-process run of the same scenario
have the same digests when they computed the same thing, bit for bit. A planned fsw restart
(``fault.fsw_restart_s``) is flown as the plant node and ``hil run`` fly it: no fsw over the down
ticks, then a new app (its own digest, as a new process has) from the rejoin tick.
"""

from __future__ import annotations

from fsw import main as fsw_main
from interfaces.can.digest import RunDigest
from plant_sim import main as plant_main
from plant_sim.faults import FrameFaults

_BAD = ("crc", "malformed")  #: the fsw codec's drop reasons that FswNode reports to the app


class InProcessRun:
    """One scenario's app and plant, coupled frame by frame (see the module docstring)."""

    def __init__(self, scenario, csv_file=None) -> None:
        from tools import apps

        from tools import coefficients

        module = apps.get(scenario.app).fsw
        self._scenario = scenario
        self._tables = coefficients.module_for(scenario.app, scenario.fsw_params)
        self._new_param_table = module.new_param_table
        self._new_fsw()
        self.model, self.plant_codec = plant_main.build(scenario.app, scenario.plant, csv_file)
        self.faults = FrameFaults(self.model.frame_faults, self.plant_codec, self.app.period_s)
        self.ticks = 0
        self.fsw_rejoins = 0
        self.digest_plant = RunDigest()

    def _new_fsw(self) -> None:
        """A flight software as a new fsw process starts: app, codec and digest made afresh."""
        table = self._new_param_table()
        table.update(self._scenario.fsw_params)
        self.app, self.fsw_codec = fsw_main.build(self._scenario.app, table, None, self._tables)
        self.digest_fsw = RunDigest()

    def _fsw_down(self, k: int) -> None:
        """Tick ``k`` of a planned fsw restart's down time: the sensors sample, nobody hears."""
        model, faults = self.model, self.faults
        for name, signals in model.sensor_frames(k):
            faults.sensor_frames(name, signals, k, k * self.app.period_s)
        faults.tick_frames(k, k * self.app.period_s)
        model.advance(k)
        self.digest_plant.state(model.digest_state())
        self.ticks += 1

    def _rejoin(self) -> None:
        """The new fsw joins (:meth:`plant_sim.node.PlantNode._restart_fsw`)."""
        self._new_fsw()
        self.plant_codec.resync_rx()
        self.fsw_rejoins += 1
        self.faults.injected["fsw_restarts"] += 1

    def run(self, max_ticks: int | None = None) -> int:
        """Run until the model finishes (or until ``max_ticks`` ticks have run in all); returns
        the number of ticks run so far. A later call goes on where this one stopped."""
        app, model = self.app, self.model
        enc_f, dec_p = self.fsw_codec.encode, self.plant_codec.decode
        n = model.n_ticks if max_ticks is None else min(model.n_ticks, max_ticks)
        dig_f, dig_p = self.digest_fsw, self.digest_plant
        to_fsw = self._to_fsw
        faults, command = self.faults, self.faults.command
        restart, rejoin = faults.restart_tick, faults.rejoin_tick
        for k in range(self.ticks, n):
            last = model.finished  # as PlantNode: the tick after the model finished carries STOP
            if restart <= k <= rejoin and restart >= 0:  # fault.fsw_restart_s (plant_sim.faults)
                if k < rejoin:
                    self._fsw_down(k)
                    if last:
                        break
                    continue
                self._rejoin()
                app, enc_f, dig_f = self.app, self.fsw_codec.encode, self.digest_fsw
            stamp = k * app.period_s
            for name, signals in model.sensor_frames(k):
                for msg in faults.sensor_frames(name, signals, k, stamp):
                    to_fsw(msg)
            for msg in faults.tick_frames(k, stamp):
                to_fsw(msg)
            app.executive.run_tick(k)
            dig_f.tick(k)
            for name, signals in app.tx_frames(k):
                msg = enc_f(name, signals, stamp)
                dig_f.frame(msg.arbitration_id, msg.data)
                decoded = dec_p(msg)
                if decoded is not None:
                    dig_p.frame(msg.arbitration_id, msg.data)
                    model.on_input(decoded[0], command(decoded[0], decoded[1], k))
            model.advance(k)
            dig_p.state(model.digest_state())
            self.ticks += 1
            if last:
                break
        return self.ticks

    def _to_fsw(self, msg) -> None:
        """A plant frame onto the (absent) bus: the plant's digest, then the fsw's decoder."""
        self.digest_plant.frame(msg.arbitration_id, msg.data)
        codec = self.fsw_codec
        decoded = codec.decode(msg)
        if decoded is not None:
            self.digest_fsw.frame(msg.arbitration_id, msg.data)
            self.app.on_input(*decoded)
        elif codec.last_error in _BAD:
            name = codec.name_of(msg.arbitration_id)
            if name in self.app.rx_names:
                self.app.on_corrupt(name)
