"""`run --out` writes `bus.ch10`, the buses as a flight-test recorder would have written them
(IRIG 106 Chapter 10), and a real reader, pychapter10, reads every transfer of `bus.csv` back.

pychapter10 skips a packet it finds bad without a word (it searches for the next sync), so
the packets are also counted by walking the file's own lengths: a skipped packet fails.
It reads the 1553 time-tag bits and the UART parity bit from the wrong place, and dates its
messages from the last time packet it read; the test reads those fields from the raw bytes.
"""

import collections
import csv
import datetime
import decimal
import os
import pathlib
import struct
import subprocess

import pytest

chapter10 = pytest.importorskip("chapter10")

REPO = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
CLI = TARGET / "debug" / "rocketsim"
# The paper vehicle's initial.epoch, and its start_s (the relative time counter's zero).
EPOCH = datetime.datetime(2008, 6, 1, 12, 0, 0)
START_S = decimal.Decimal("-1")
# A flight with a fault of every kind the 1553B bus and the 458 link have.
FAULTS = [
    "servo2:parity@10",
    "servo2:message-error@12",
    "imu2:message-error@15",
    "imu1:no-response@30",
    "bus-a:lost@50",
    "link458:corrupt@11",
    "link458:drop@20",
]
ME, TIMEOUT, WORD_ERROR, WORD_COUNT_ERROR = 1 << 12, 1 << 9, 1 << 3, 1 << 5


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    if not CLI.exists():
        pytest.fail(f"{CLI} is not built: run `cargo build -p rocketsim-cli`")
    d = tmp_path_factory.mktemp("ch10")
    args = [str(CLI), "run", "--fidelity", "rigid-body", "--out", str(d)]
    for f in FAULTS:
        args += ["--fault", f]
    subprocess.run(args, capture_output=True, text=True, check=True)
    rows = list(csv.DictReader(open(d / "bus.csv")))
    raw = (d / "bus.ch10").read_bytes()
    packets = list(chapter10.C10(str(d / "bus.ch10")))
    return rows, raw, packets


def ticks(time_s):
    """A bus.csv time (an exact decimal) on the 10 MHz counter from the run's start."""
    t = (decimal.Decimal(time_s) - START_S) * 10_000_000
    assert t == t.to_integral_value(), time_s
    return int(t)


def walk(raw):
    """Every packet of the file by its own header: (offset, channel, data type, sequence, rtc)."""
    out, at = [], 0
    while at < len(raw):
        sync, channel, plen, dlen, version, seq, flags, dtype = struct.unpack_from(
            "<HHIIBBBB", raw, at
        )
        assert sync == 0xEB25 and version == 0x03 and flags == 0
        assert plen % 4 == 0 and 24 + dlen <= plen <= 24 + dlen + 3
        words = struct.unpack_from("<12H", raw, at)
        assert sum(words[:11]) & 0xFFFF == words[11], f"header checksum at {at}"
        rtc = int.from_bytes(raw[at + 16 : at + 22], "little")
        out.append((at, channel, dtype, seq, rtc))
        at += plen
    assert at == len(raw)
    return out


def test_pychapter10_reads_every_packet_the_file_holds(recording):
    _, raw, packets = recording
    walked = walk(raw)
    assert len(packets) == len(walked)
    assert [(p.channel_id, p.data_type, p.rtc) for p in packets] == [
        (c, t, r) for _, c, t, _, r in walked
    ]
    # The sequence number counts each channel's packets, modulo 256.
    per_channel = collections.defaultdict(list)
    for _, c, _, seq, _ in walked:
        per_channel[c].append(seq)
    for seqs in per_channel.values():
        assert seqs == [k % 256 for k in range(len(seqs))]
    # In time order, the setup record first.
    rtcs = [r for *_, r in walked]
    assert rtcs == sorted(rtcs)
    assert (packets[0].channel_id, packets[0].data_type) == (0, 0x01)


def test_the_setup_record_names_each_channel(recording):
    _, _, packets = recording
    tmats = packets[0]
    assert tmats.version == 7 and tmats.format == 0
    def by_index(key):
        return {k.split(b"-")[-1]: v.decode() for k, v in tmats[key].items()}

    ids, kinds = by_index("R-1\\TK1"), by_index("R-1\\CDT")
    assert {ids[n]: kinds[n] for n in ids} == {"1": "TIMEIN", "2": "1553IN", "3": "UARTIN"}
    names = [v.decode() for v in tmats["R-1\\DSI"].values()]
    assert names == ["TIME", "main", "link458"]
    assert tmats["G\\106"] == {b"G\\106": b"07"}


def test_the_setup_record_describes_the_1553_link_and_every_command_word_on_it(recording):
    # The 1553 channel's packets are data format 1 (R-1\BTF); its data link (R-1\CDLN) has
    # its B group: one 1553 bus, and a message — RT, subaddress or mode, direction, count
    # or code, in binary — for every command word bus.csv holds, the status inquiries too.
    rows, _, packets = recording
    tmats = packets[0]

    def by_index(key):
        return {k.split(b"-", 2)[-1].decode(): v.decode() for k, v in tmats[key].items()}

    assert by_index("R-1\\BTF") == {"2": "1"}
    assert by_index("R-1\\CDLN")["2"] == "main"
    assert tmats["B-1\\DLN"] == {b"B-1\\DLN": b"main"}
    assert by_index("B-1\\BT") == {"1": "1553"}
    fields = {a: by_index(f"B-1\\{a}") for a in ("TRA", "TRM", "STA", "DWC", "TRN")}
    n = int(tmats["B-1\\NMS\\N"][b"B-1\\NMS\\N-1"])
    assert len(fields["TRA"]) == n
    described = {}
    for j in fields["TRA"]:
        command = (int(fields["TRA"][j], 2) << 11 | int(fields["TRM"][j], 2) << 10
                   | int(fields["STA"][j], 2) << 5 | int(fields["DWC"][j], 2))
        described[command] = fields["TRN"][j]
    sent = {int(r["command_word"], 16) for r in rows if r["bus"] in ("A", "B")}
    assert sent <= set(described), sorted(hex(c) for c in sent - set(described))
    # The terminals by name: the servo controller's status inquiry (RT 3, mode code 2).
    assert described[0x1C02] == "servo2"


def test_time_packets_carry_the_epoch_plus_the_flight_time_every_second(recording):
    rows, _, packets = recording
    times = [p for p in packets if p.data_type == 0x11]
    assert packets[1] is times[0] and times[0].rtc == 0
    # The month-and-year form: pychapter10 reads the year from it (the day-of-year form
    # would be dated this year).
    assert all(p.date_format == 1 and p.leap == 1 and p.channel_id == 1 for p in times)
    # From the recorder's real-time clock (time format 3), its internal source (0): no IRIG
    # time code feeds a simulated recorder.
    assert all(p.time_format == 3 and p.time_source == 0 for p in times)
    for p in times:
        want = EPOCH + datetime.timedelta(microseconds=int(START_S * 10**6) + p.rtc // 10)
        assert p.time == want
    gaps = [b.rtc - a.rtc for a, b in zip(times, times[1:])]
    assert set(gaps) == {10_000_000}
    assert times[-1].rtc >= ticks(rows[-1]["time_s"]) - 10_000_000


def mil1553_messages(raw, packets):
    out = []
    for (at, *_), p in zip(walk(raw), packets):
        if p.data_type != 0x19:
            continue
        csdw = struct.unpack_from("<I", raw, at + 24)[0]
        # Time-tag bits 31-30 = 01: the time stamp is the command word's first bit.
        assert csdw >> 30 == 0b01 and csdw & 0xFFFFFF == p.count
        msgs = list(p)
        assert len(msgs) == p.count
        # At most 100 ms per packet.
        assert msgs[-1].ipts - msgs[0].ipts < 1_000_000 and p.rtc == msgs[0].ipts
        out.extend(msgs)
    return out


def test_every_1553_transfer_of_bus_csv_reads_back_with_its_words_and_time(recording):
    rows, raw, packets = recording
    mil = [r for r in rows if r["bus"] in ("A", "B")]
    msgs = mil1553_messages(raw, packets)
    assert len(msgs) == len(mil)
    outcomes = collections.Counter()
    inquiries = 0
    for r, m in zip(mil, msgs):
        assert m.ipts == ticks(r["time_s"])
        utc = EPOCH + datetime.timedelta(seconds=float(decimal.Decimal(r["time_s"])))
        assert abs((m.get_time() - utc).total_seconds()) <= 1e-6
        command = int(r["command_word"], 16)
        status = [int(r["status_word"], 16)] if r["status_word"] else []
        data = [int(w, 16) for w in r["data_words"].split()]
        transmit = command & 0x0400 != 0
        want = [command] + (status + data if transmit else data + status)
        words = list(struct.unpack(f"<{len(m.data) // 2}H", m.data))
        assert words == want and m.length == 2 * len(want)
        assert m.bus == (r["bus"] == "B")
        # The response time the recorder measures: 8 µs dead time + 2 = 10.0 µs.
        assert m.gap_time == (100 if status else 0)
        bits = m.me << 12 | m.timeout << 9 | m.we << 3 | m.le << 5
        o = r["outcome"]
        outcomes[o] += 1
        if o == "ok":
            assert bits == 0
        elif o in ("no-response", "bus-lost"):
            assert bits == ME | TIMEOUT and not status
        elif o == "parity-error":
            assert bits == ME | WORD_ERROR | (0 if transmit else TIMEOUT)
        elif o == "message-error":
            # The RT's status word says it: bit 10. A transmit command answered by the status
            # alone lacks its data words; a receive command, or the controller's status
            # inquiry after a silence (mode code 2, transmit status word: subaddress 0, code
            # 2, no data), is a well-formed message.
            assert status and status[0] & 0x0400
            inquiry = (command >> 5) & 0x1F == 0 and command & 0x1F == 2
            inquiries += inquiry
            assert bits == (ME | WORD_COUNT_ERROR if transmit and not inquiry else 0)
            assert not (transmit and data)
    # A parity error is a bit flipped on the wire, recorded as it arrived: the words of the
    # failed try and of its retry on B (the same words sent again) differ in one bit.
    recorded = [(r, list(struct.unpack(f"<{len(m.data) // 2}H", m.data))) for r, m in zip(mil, msgs)]
    parity = [k for k, (r, _) in enumerate(recorded) if r["outcome"] == "parity-error"]
    assert parity
    for k in parity:
        command = recorded[k][1][0]
        retry = next(w for r, w in recorded[k + 1:] if r["bus"] == "B" and w[0] == command)
        flipped = [a ^ b for a, b in zip(recorded[k][1], retry) if a != b]
        assert len(flipped) == 1 and bin(flipped[0]).count("1") == 1, (recorded[k], retry)
    # The faulted flight's read-back (the closing note quotes it).
    print("\n1553 messages", len(msgs), dict(outcomes), "status inquiries answered", inquiries)
    print("time packets", sum(p.data_type == 0x11 for p in packets))
    assert set(outcomes) == {"ok", "no-response", "bus-lost", "parity-error", "message-error"}
    # The servo controller's parity error: its status read by mode code 2.
    assert inquiries == 1


def test_every_458_frame_reads_back_as_uart_data(recording):
    rows, raw, packets = recording
    link = [r for r in rows if r["bus"] == "link458"]
    frames, headers = [], []
    for (at, *_), p in zip(walk(raw), packets):
        if p.data_type == 0x50:
            # Bit 31: each character group has its time stamp.
            assert struct.unpack_from("<I", raw, at + 24)[0] == 1 << 31
            msgs = list(p)
            frames.extend(msgs)
            # The data headers from the raw bytes (pychapter10 reads the parity bit, 31, as
            # part of the subchannel).
            k = at + 28
            for m in msgs:
                headers.append(struct.unpack_from("<I", raw, k + 8)[0])
                k += 12 + len(m.data) + len(m.data) % 2
    assert len(frames) == len(link)
    for r, m, h in zip(link, frames, headers):
        assert m.ipts == ticks(r["time_s"])
        assert list(m.data) == [int(b, 16) for b in r["data_words"].split()]
        assert h & 0xFFFF == len(m.data) and (h >> 16) & 0x3FFF == 0
        # The corrupted frame's flipped bit, caught by the line's odd parity.
        assert (h >> 31 == 1) == (r["outcome"] == "parity-error")
    assert sum(h >> 31 for h in headers) == 1
    # The dropped byte's frame is one byte short.
    assert {len(m.data) for m in frames} == {28, 27}


def test_a_time_packet_comes_before_any_data_when_the_epoch_is_off_the_10_ms(tmp_path):
    # An epoch 5 ms past a 10 ms instant of UTC, which time data format 1 cannot state: the
    # counter's zero is the 10 ms instant before the run's start, the first packet after the
    # setup record a time packet stating it, and pychapter10 dates every 1553 message from
    # the time packets to the epoch plus its bus.csv time.
    out = tmp_path / "off"
    subprocess.run([str(CLI), "run", "--fidelity", "rigid-body", "--until", "3", "--out", str(out),
                    "--set", 'initial.epoch="2008-06-01 12:00:00.005"'],
                   capture_output=True, text=True, check=True)
    raw = (out / "bus.ch10").read_bytes()
    walked = walk(raw)
    assert [(c, t, r) for _, c, t, _, r in walked[:2]] == [(0, 0x01, 0), (1, 0x11, 0)]
    packets = list(chapter10.C10(str(out / "bus.ch10")))
    assert len(packets) == len(walked)
    assert packets[1].time == datetime.datetime(2008, 6, 1, 11, 59, 59)
    epoch = EPOCH + datetime.timedelta(milliseconds=5)
    rows = [r for r in csv.DictReader(open(out / "bus.csv")) if r["bus"] in ("A", "B")]
    msgs = mil1553_messages(raw, packets)
    assert len(msgs) == len(rows) > 100
    for r, m in zip(rows, msgs):
        utc = epoch + datetime.timedelta(seconds=float(decimal.Decimal(r["time_s"])))
        assert abs((m.get_time() - utc).total_seconds()) <= 1e-6, (r["time_s"], m.get_time())


def test_a_flight_from_python_writes_the_same_files_as_the_cli(tmp_path):
    import rocketsim

    v = rocketsim.Vehicle.default()
    f = rocketsim.simulate(v, until=2.0)
    files = f.write(tmp_path / "py", v)
    assert files == [
        "trajectory.csv",
        "events.csv",
        "gimbals.csv",
        "bus.csv",
        "bus_decoded.csv",
        "bus.ch10",
        "flight.czml",
        "flight.kml",
    ]
    subprocess.run(
        [str(CLI), "run", "--fidelity", "rigid-body", "--until", "2", "--out", str(tmp_path / "cli")],
        capture_output=True,
        check=True,
    )
    for name in ("bus.csv", "bus_decoded.csv", "bus.ch10", "trajectory.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # pychapter10 reads the Python-written file as well.
    assert sum(1 for _ in chapter10.C10(str(tmp_path / "py" / "bus.ch10"))) > 3
    other = rocketsim.Vehicle.from_toml(
        (REPO / "data/paper/vehicle.toml").read_text().replace(
            'name = "paper-two-stage-four-boosters"', 'name = "other"'
        ),
        base_dir=REPO / "data/paper",
    )
    with pytest.raises(ValueError, match="give the vehicle it flew"):
        f.write(tmp_path / "bad", other)
