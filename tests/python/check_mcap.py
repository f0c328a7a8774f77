#!/usr/bin/env python3
"""Independent check of a saac-console log with the PyPI `mcap` package.

Usage: python3 tests/python/check_mcap.py LOG.mcap [--periods N]

Needs `pip install mcap zstandard`. Prints one summary line and exits 0 when the log is
sound; prints the first failure and exits 1 otherwise (2 for usage or missing modules).
"""

import argparse
import json
import math
import sys

try:
    from mcap.reader import make_reader
    import zstandard  # noqa: F401  (mcap needs it for zstd chunks)
except ImportError as e:
    print(f"check_mcap: missing Python module ({e}); pip install mcap zstandard", file=sys.stderr)
    sys.exit(2)

CYCLE_TOPIC = "/saac/cycle"
EVENT_TOPIC = "/saac/event"
EXPECTED_SCHEMAS = {CYCLE_TOPIC: "saac.Cycle", EVENT_TOPIC: "foxglove.Log"}
NON_FINITE = {"NaN", "inf", "-inf"}
LOG_FIELDS = {"timestamp": dict, "level": int, "message": str, "name": str, "file": str, "line": int}
SAAC_KEYS = {"program_version", "profile_name", "backend", "controller", "pace", "period_s",
             "start_epoch_ns", "schema_version"}


class CheckFailed(Exception):
    pass


def check(cond, message):
    if not cond:
        raise CheckFailed(message)


def is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def value_fits(value, prop):
    """Whether a decoded value has the type (and enum member) its schema property says."""
    types = prop.get("type")
    types = types if isinstance(types, list) else [types]
    if "enum" in prop and value not in prop["enum"]:
        return False
    for t in types:
        if t == "integer" and is_int(value) and value >= prop.get("minimum", value):
            return True
        if t == "number" and (is_int(value) or isinstance(value, float)):
            return True
        # Our strings are enum members or the non-finite spellings of json_f64.
        if t == "string" and isinstance(value, str) and ("enum" in prop or value in NON_FINITE):
            return True
    return False


def check_schemas_and_channels(summary):
    channels = {}
    for ch in summary.channels.values():
        if ch.topic in EXPECTED_SCHEMAS:
            check(ch.topic not in channels, f"two channels on {ch.topic}")
            channels[ch.topic] = ch
    for topic, schema_name in EXPECTED_SCHEMAS.items():
        check(topic in channels, f"no {topic} channel")
        ch = channels[topic]
        check(ch.message_encoding == "json", f"{topic}: message encoding {ch.message_encoding!r}, not json")
        schema = summary.schemas.get(ch.schema_id)
        check(schema is not None, f"{topic}: schema {ch.schema_id} missing from the summary")
        check(schema.name == schema_name, f"{topic}: schema {schema.name!r}, not {schema_name!r}")
        check(schema.encoding == "jsonschema", f"{schema.name}: encoding {schema.encoding!r}")
        try:
            parsed = json.loads(schema.data)
        except ValueError as e:
            raise CheckFailed(f"{schema.name}: schema text is not JSON: {e}")
        check(isinstance(parsed.get("properties"), dict), f"{schema.name}: schema has no properties")
        ch.parsed_schema = parsed
    return channels


def check_cycles(reader, channel, periods):
    props = channel.parsed_schema["properties"]
    names = set(props)
    count, last_time = 0, None
    tasks = []  # the task states in the order they came, each once per stretch
    on_path = {}  # pass -> |e_f| of its periods on the path
    for _, _, msg in reader.iter_messages(topics=[CYCLE_TOPIC], log_time_order=False):
        try:
            c = json.loads(msg.data)
        except ValueError as e:
            raise CheckFailed(f"{CYCLE_TOPIC} message {count} is not JSON: {e}")
        check(isinstance(c, dict), f"{CYCLE_TOPIC} message {count} is not an object")
        missing, extra = names - set(c), set(c) - names
        check(not missing, f"{CYCLE_TOPIC} message {count} lacks {sorted(missing)}")
        check(not extra, f"{CYCLE_TOPIC} message {count} has fields not in the schema: {sorted(extra)}")
        for k in names:
            check(value_fits(c[k], props[k]), f"{CYCLE_TOPIC} message {count}: {k} = {c[k]!r} does not fit {props[k].get('type')}")
        check(c["n"] == count, f"{CYCLE_TOPIC}: period n = {c['n']} where {count} was due (gap or repeat)")
        check(last_time is None or msg.log_time >= last_time,
              f"{CYCLE_TOPIC}: log_time goes back at n = {count}")
        last_time = msg.log_time
        if not tasks or tasks[-1] != c["task"]:
            tasks.append(c["task"])
        # The tool pressing on the path during a pass (pass 0 is between passes), as the
        # report counts a pass's error; non-finite forces come as strings and do not count.
        pressing = c["task"] in ("running", "paused", "dwell") and c["phase"] != "free"
        if pressing and c["mode"] == "run" and c["pass"] > 0:
            f_d, f_e = c["f_d_n"], c["f_e_n"]
            if not isinstance(f_d, str) and not isinstance(f_e, str) and math.isfinite(f_d - f_e):
                on_path.setdefault(c["pass"], []).append(abs(f_d - f_e))
        count += 1
    if periods is not None:
        check(count == periods, f"{count} periods, expected {periods}")
    return count, tasks, on_path


def check_passes(metadata, on_path):
    """The report's per-pass figures against the same figures computed here from the
    periods. Returns how many passes agreed (0 without a report or a task)."""
    if "report" not in metadata:
        return 0
    passes = json.loads(metadata["report"]["json"]).get("passes", [])
    for p in passes:
        errs = on_path.get(p["pass"], [])
        mean = sum(errs) / len(errs) if errs else 0.0
        peak = max(errs, default=0.0)
        check(math.isclose(p["mean_abs_error_n"], mean, rel_tol=1e-9, abs_tol=1e-12),
              f"pass {p['pass']}: report mean |e_f| {p['mean_abs_error_n']}, periods give {mean}")
        check(math.isclose(p["max_abs_error_n"], peak, rel_tol=1e-12, abs_tol=1e-12),
              f"pass {p['pass']}: report max |e_f| {p['max_abs_error_n']}, periods give {peak}")
    check(len(passes) == len(on_path), f"report has {len(passes)} passes, periods {sorted(on_path)}")
    return len(passes)


def check_events(reader):
    count = 0
    for _, _, msg in reader.iter_messages(topics=[EVENT_TOPIC], log_time_order=False):
        e = json.loads(msg.data)
        for field, kind in LOG_FIELDS.items():
            check(field in e, f"{EVENT_TOPIC} message {count} lacks {field}")
            ok = is_int(e[field]) if kind is int else isinstance(e[field], kind)
            check(ok, f"{EVENT_TOPIC} message {count}: {field} = {e[field]!r} is not {kind.__name__}")
        check(is_int(e["timestamp"].get("sec")) and is_int(e["timestamp"].get("nsec")),
              f"{EVENT_TOPIC} message {count}: timestamp needs integer sec and nsec")
        check(1 <= e["level"] <= 5, f"{EVENT_TOPIC} message {count}: level {e['level']} outside 1..5")
        count += 1
    return count


def check_metadata_and_attachment(reader, metadata):
    check("saac" in metadata, "no \"saac\" metadata record")
    missing = SAAC_KEYS - set(metadata["saac"])
    check(not missing, f"\"saac\" metadata lacks {sorted(missing)}")
    check("profile" in metadata, "no \"profile\" metadata record")
    check("toml" in metadata["profile"], "\"profile\" metadata lacks toml")
    profiles = [a for a in reader.iter_attachments() if a.media_type == "application/toml"]
    check(profiles, "no application/toml attachment (the profile file)")
    task = metadata.get("task")
    if task is not None:
        check(task.get("toml", "").strip(), "\"task\" metadata lacks toml")
    return profiles[0].name, task is not None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log")
    parser.add_argument("--periods", type=int, help="expected number of /saac/cycle messages")
    args = parser.parse_args()
    try:
        with open(args.log, "rb") as f:
            reader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            check(summary is not None, "no summary section (was the log finished?)")
            channels = check_schemas_and_channels(summary)
            periods, tasks, on_path = check_cycles(reader, channels[CYCLE_TOPIC], args.periods)
            events = check_events(reader)
            counts = summary.statistics.channel_message_counts if summary.statistics else {}
            for topic, n in ((CYCLE_TOPIC, periods), (EVENT_TOPIC, events)):
                counted = counts.get(channels[topic].id, 0)
                check(counted == n, f"{topic}: statistics count {counted}, file holds {n}")
            metadata = {m.name: m.metadata for m in reader.iter_metadata()}
            profile, has_task = check_metadata_and_attachment(reader, metadata)
            # A run whose periods carry a task state carries the task it ran.
            ran_task = any(t != "none" for t in tasks)
            check(has_task or not ran_task, f"task states {tasks} but no \"task\" metadata")
            passes = check_passes(metadata, on_path)
    except CheckFailed as e:
        print(f"FAIL {args.log}: {e}")
        return 1
    except Exception as e:  # the mcap package's own errors: truncation, bad CRC, ...
        print(f"FAIL {args.log}: cannot read it: {type(e).__name__}: {e}")
        return 1
    n_range = f" (n 0..{periods - 1})" if periods else ""
    print(f"ok {args.log}: {periods} periods{n_range}, {events} events, "
          f"{len(summary.chunk_indexes)} chunks, metadata saac+profile{'+task' if has_task else ''}, "
          f"attachment {profile}" + (f", task {'>'.join(tasks)}" if has_task else "")
          + (f", {passes} passes agree with the report" if passes else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
