#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) from the project's own
files: short pieces of the shared press logs (CSV, and as LCM logs made by forge-log-convert),
the committed case and material files, and the twin's messages from a forge-replay of the 673 K
log. Run from the repository root after a release build:

    python3 tests/fuzz/make_seed_corpus.py build

The corpora are committed; this script only says where each seed came from."""
import os
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, 'tests', 'fuzz', 'corpus')
LOGS = os.path.join(ROOT, 'tests', 'data', 'press-logs')


def write(target, name, data):
    os.makedirs(os.path.join(CORPUS, target), exist_ok=True)
    with open(os.path.join(CORPUS, target, name), 'wb') as f:
        f.write(data)


def csv_piece(log, first, count):
    """The comment and header lines of `log` and `count` data rows from row `first`."""
    lines = open(os.path.join(LOGS, log), 'rb').read().splitlines(keepends=True)
    head = [l for l in lines if l.startswith(b'#') or l.startswith(b'time_s')]
    rows = [l for l in lines if l[:1].isdigit()]
    return b''.join(head + rows[first:first + count])


def lcm_events(path):
    """(channel, payload) of every event of an LCM log (lcm-logger's format)."""
    data = open(path, 'rb').read()
    events, at = [], 0
    while at + 28 <= len(data):
        magic, _, _, channel_len, data_len = struct.unpack('>IqqII', data[at:at + 28])
        assert magic == 0xEDA1DA01, path
        at += 28
        channel = data[at:at + channel_len].decode()
        at += channel_len
        events.append((channel, data[at:at + data_len]))
        at += data_len
    return events


def write_gaps(payloads):
    """The stroke start followed by its clock jumping 100 s (a dwell) and a day (the stroke
    abandoned) ahead, ten more samples at the ram speed: the twin's gap rules."""
    records = [payloads[i:i + 66] for i in range(0, len(payloads), 66)]
    fingerprint, layout = records[0][:8], '>qqdddddh'
    last = list(struct.unpack(layout, records[-1][8:]))
    for jump_us, name in ((100_000_000, 'dwell-100s'), (86_400_000_000, 'abandon-1day')):
        after = []
        for k in range(1, 11):
            v = list(last)
            v[0], v[1], v[2] = last[0] + jump_us + k * 10_000, last[1] + k, last[2] + k * 25.4e-6
            after.append(fingerprint + struct.pack(layout, *v))
        write('twin_measurement', name + '.bin', payloads + b''.join(after))


def main(build):
    shutil.rmtree(CORPUS, ignore_errors=True)
    nominal, faulty = 'axial-7075-673K-2.54mm_s.csv', 'axial-7075-673K-2.54mm_s-faulty.csv'
    # The CSV reader: pieces of the logs, and the dialect of data-acquisition exports.
    write('press_csv', 'nominal-approach-contact.csv', csv_piece(nominal, 40, 20))
    write('press_csv', 'faulty-nan-and-swapped.csv', csv_piece(faulty, 190, 30))
    header = b'time_s,ram_position_mm,load_kN,billet_temperature_C,top_die_temperature_C,' \
             b'bottom_die_temperature_C'
    write('press_csv', 'bom-crlf-empty-trailing-comma.csv',
          b'\xef\xbb\xbf' + header + b',\r\n0.00,-1.0,,400,,400,\r\n0.01,-0.9,0.1,nan,400,400,\r\n')
    # Case and material files.
    for case in ('axial-673K-2.54mm_s-calibrated.toml',
                 'axial-673K-2.54mm_s-tabulated-implicit.toml', 'lateral-30mm_s-table1.toml'):
        write('case_toml', case, open(os.path.join(ROOT, 'cases', case), 'rb').read())
    for material in sorted(os.listdir(os.path.join(ROOT, 'cases', 'materials'))):
        write('material_toml', material,
              open(os.path.join(ROOT, 'cases', 'materials', material), 'rb').read())
    # LCM logs and the measurements they hold.
    convert = os.path.join(build, 'replay', 'presslog', 'forge-log-convert')
    replay = os.path.join(build, 'replay', 'forge_replay', 'forge-replay')
    with tempfile.TemporaryDirectory() as tmp:
        pieces = {'approach-contact': (nominal, 40, 20), 'forming': (nominal, 200, 30),
                  'faulty-glitch-dropout': (faulty, 300, 80)}
        for name, (log, first, count) in pieces.items():
            csv, lcmlog = os.path.join(tmp, name + '.csv'), os.path.join(tmp, name + '.lcmlog')
            open(csv, 'wb').write(csv_piece(log, first, count))
            subprocess.run([convert, csv, lcmlog], check=True, stdout=subprocess.DEVNULL)
            write('lcm_log', name + '.lcmlog', open(lcmlog, 'rb').read())
            payloads = b''.join(p for _, p in lcm_events(lcmlog))
            write('twin_measurement', name + '.bin', payloads)
            if name == 'approach-contact':
                write_gaps(payloads)
        out, csv = os.path.join(tmp, 'replay'), os.path.join(tmp, 'stroke-start.csv')
        open(csv, 'wb').write(csv_piece(nominal, 40, 80))  # contact at row 50
        subprocess.run([replay, '--case', os.path.join(ROOT, 'tests/twin/data/twin-673K.toml'),
                        '--log', csv, '--out', out], check=True, stdout=subprocess.DEVNULL)
        by_channel = {}
        for channel, payload in lcm_events(os.path.join(out, 'predictions.lcmlog')):
            by_channel.setdefault(channel, []).append(payload)
        kinds = {'FORGE_TWIN_PREDICTION': 0, 'FORGE_TWIN_FIELD': 1, 'FORGE_TWIN_STATUS': 2}
        for channel, kind in kinds.items():
            payloads = by_channel.get(channel, [])[:2 if kind == 1 else 8]
            write('twin_messages', channel.lower() + '.bin', bytes([kind]) + b''.join(payloads))
        write('twin_messages', 'timing-undecodable.bin', bytes([3]) + bytes(64))


if __name__ == '__main__':
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, 'build'))
