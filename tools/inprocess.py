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
have the same digests when they computed the same thing, bit for bit.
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

        module = apps.get(scenario.app).fsw
        table = module.new_param_table()
        table.update(scenario.fsw_params)
        from tools import coefficients
        tables = coefficients.module_for(scenario.app, scenario.fsw_params)
        self.app, self.fsw_codec = fsw_main.build(scenario.app, table, None, tables)
        self.model, self.plant_codec = plant_main.build(scenario.app, scenario.plant, csv_file)
        self.faults = FrameFaults(self.model.frame_faults, self.plant_codec, self.app.period_s)
        self.ticks = 0
        self.digest_fsw = RunDigest()
        self.digest_plant = RunDigest()

    def run(self, max_ticks: int | None = None) -> int:
        """Run until the model finishes (or until ``max_ticks`` ticks have run in all); returns
        the number of ticks run so far. A later call goes on where this one stopped.

        Without faults set (``faults.active`` false) :class:`FrameFaults` passes every frame
        through unchanged, so the loop encodes the sensor frames itself and skips it (the
        digests are the same either way: ``tests/tools/test_inprocess_faults.py``)."""
        app, model = self.app, self.model
        enc_f, dec_p = self.fsw_codec.encode, self.plant_codec.decode
        n = model.n_ticks if max_ticks is None else min(model.n_ticks, max_ticks)
        dig_p_frame = self.digest_plant.frame
        dig_f_frame, dig_f_tick = self.digest_fsw.frame, self.digest_fsw.tick
        dig_p_state = self.digest_plant.state
        to_fsw = self._deliver()
        faults, command = self.faults, self.faults.command
        plain = not faults.active
        enc_p = self.plant_codec.encode
        sensor_frames, run_tick, tx_frames = model.sensor_frames, app.executive.run_tick, app.tx_frames
        on_input, advance, state = model.on_input, model.advance, model.digest_state
        period = app.period_s
        for k in range(self.ticks, n):
            last = model.finished  # as PlantNode: the tick after the model finished carries STOP
            stamp = k * period
            if plain:
                for name, signals in sensor_frames(k):
                    msg = enc_p(name, signals, stamp)
                    dig_p_frame(msg.arbitration_id, msg.data)
                    to_fsw(msg)
            else:
                for name, signals in sensor_frames(k):
                    for msg in faults.sensor_frames(name, signals, k, stamp):
                        dig_p_frame(msg.arbitration_id, msg.data)
                        to_fsw(msg)
                for msg in faults.tick_frames(k, stamp):
                    dig_p_frame(msg.arbitration_id, msg.data)
                    to_fsw(msg)
            run_tick(k)
            dig_f_tick(k)
            for name, signals in tx_frames(k):
                msg = enc_f(name, signals, stamp)
                dig_f_frame(msg.arbitration_id, msg.data)
                decoded = dec_p(msg)
                if decoded is not None:
                    dig_p_frame(msg.arbitration_id, msg.data)
                    on_input(decoded[0], decoded[1] if plain else command(decoded[0], decoded[1], k))
            advance(k)
            dig_p_state(state())
            self.ticks += 1
            if last:
                break
        return self.ticks

    def _deliver(self):
        """The function that puts a plant frame (already in the plant's digest) into the fsw's
        decoder, its digest and the app, as :class:`fsw.node.FswNode` does."""
        codec, app = self.fsw_codec, self.app
        decode, dig_frame, on_input = codec.decode, self.digest_fsw.frame, app.on_input
        rx_names = app.rx_names

        def to_fsw(msg) -> None:
            decoded = decode(msg)
            if decoded is not None:
                dig_frame(msg.arbitration_id, msg.data)
                on_input(decoded[0], decoded[1])
            elif codec.last_error in _BAD:
                name = codec.name_of(msg.arbitration_id)
                if name in rx_names:
                    app.on_corrupt(name)
        return to_fsw
