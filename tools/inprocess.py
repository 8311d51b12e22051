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

from array import array

from fsw import main as fsw_main
from interfaces.can.digest import RunDigest, frame_header, tick_bytes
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
        the number of ticks run so far. A later call goes on where this one stopped.

        Without faults set (``faults.active`` false) :class:`FrameFaults` passes every frame
        through unchanged, so the loop encodes the sensor frames itself and skips it (the
        digests are the same either way: ``tests/tools/test_inprocess_faults.py``). Each frame
        runs its own codec functions, bound once (``frame_encoder`` / ``frame_decoder``), and
        each side's digest is fed one tick's bytes at once (:meth:`RunDigest.feed`: the same
        bytes in the same order as frame by frame, so the same digest)."""
        model = self.model
        n = model.n_ticks if max_ticks is None else min(model.n_ticks, max_ticks)
        feed_p = self.digest_plant.feed
        faults, command = self.faults, self.faults.command
        plain = not faults.active
        sensor_frames, on_input, advance, state = model.sensor_frames, model.on_input, model.advance, model.digest_state
        restart, rejoin = faults.restart_tick, faults.rejoin_tick
        pbuf, fbuf = bytearray(), bytearray()  # this tick's digest bytes: plant's, fsw's
        sensor_paths = self._paths(self.plant_codec, self.fsw_codec)
        period, run_tick, tx_frames, feed_f, on_input_f, to_fsw, command_paths = self._fsw_side(fbuf)
        for k in range(self.ticks, n):
            last = model.finished  # as PlantNode: the tick after the model finished carries STOP
            if restart <= k <= rejoin and restart >= 0:  # fault.fsw_restart_s (plant_sim.faults)
                if k < rejoin:
                    self._fsw_down(k)
                    if last:
                        break
                    continue
                self._rejoin()
                sensor_paths = self._paths(self.plant_codec, self.fsw_codec)
                period, run_tick, tx_frames, feed_f, on_input_f, to_fsw, command_paths = self._fsw_side(fbuf)
            stamp = k * period
            n_p = n_f = 0  # frames in pbuf, fbuf
            if plain:
                for name, signals in sensor_frames(k):
                    enc, head, dec = sensor_paths[name]
                    msg = enc(signals, stamp)
                    data = msg.data
                    pbuf += head
                    pbuf += data
                    n_p += 1
                    decoded = dec(msg)
                    if decoded is not None:
                        fbuf += head
                        fbuf += data
                        n_f += 1
                        on_input_f(decoded[0], decoded[1])
                    else:
                        to_fsw(msg, decoded)
            else:
                for msg in self._faulty_frames(k, stamp):
                    pbuf += frame_header(msg.arbitration_id, len(msg.data))
                    pbuf += msg.data
                    n_p += 1
                    n_f += to_fsw(msg)
            run_tick(k)
            fbuf += tick_bytes(k)
            for name, signals in tx_frames(k):
                enc, head, dec = command_paths[name]
                msg = enc(signals, stamp)
                data = msg.data
                fbuf += head
                fbuf += data
                n_f += 1
                decoded = dec(msg)
                if decoded is not None:
                    pbuf += head
                    pbuf += data
                    n_p += 1
                    on_input(decoded[0], decoded[1] if plain else command(decoded[0], decoded[1], k))
            advance(k)
            pbuf += array("d", state())  # as RunDigest.state: float64 bytes, native order
            feed_p(pbuf, n_p, 0, 1)
            feed_f(fbuf, n_f, 1, 0)
            del pbuf[:], fbuf[:]
            self.ticks += 1
            if last:
                break
        return self.ticks

    def _faulty_frames(self, k: int, stamp: float):
        """The plant's frames of tick ``k`` as its fault injector makes them: each sensor frame's
        (dropped, held back, altered, duplicated), then the tick's extra ones."""
        faults = self.faults
        for name, signals in self.model.sensor_frames(k):
            yield from faults.sensor_frames(name, signals, k, stamp)
        yield from faults.tick_frames(k, stamp)

    @staticmethod
    def _paths(sender, receiver) -> dict:
        """Frame name -> (the sender's encoder, the digest's header of the frame, the receiver's
        decoder), for every frame of the catalog."""
        return {m.name: (sender.frame_encoder(m.name), frame_header(m.frame_id, m.length),
                         receiver.frame_decoder(m.frame_id)) for m in sender.db.messages}

    def _fsw_side(self, fbuf: bytearray) -> tuple:
        """The current fsw's callables for the loop (bound again after a rejoin): period, run_tick,
        tx_frames, its digest's feed, its app's on_input, the delivery of a plant frame into
        ``fbuf`` and the paths of its frames to the plant."""
        app, codec = self.app, self.fsw_codec
        decode, on_input, rx_names = codec.decode, app.on_input, app.rx_names

        def to_fsw(msg, decoded=False) -> int:
            """A plant frame (already in the plant's digest) into the fsw's decoder (unless
            ``decoded`` is its result already), its digest bytes and the app, as
            :class:`fsw.node.FswNode` does; 1 when the fsw took it, else 0."""
            if decoded is False:
                decoded = decode(msg)
            if decoded is not None:
                fbuf.extend(frame_header(msg.arbitration_id, len(msg.data)))
                fbuf.extend(msg.data)
                on_input(decoded[0], decoded[1])
                return 1
            if codec.last_error in _BAD:
                name = codec.name_of(msg.arbitration_id)
                if name in rx_names:
                    app.on_corrupt(name)
            return 0
        return (app.period_s, app.executive.run_tick, app.tx_frames, self.digest_fsw.feed, on_input, to_fsw,
                self._paths(codec, self.plant_codec))
