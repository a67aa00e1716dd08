#!/usr/bin/env python3
"""Validate a zmpath plan log (MCAP) with the official Python readers.

    python3 crates/plan-log/tests/validate_mcap.py [--allow-unfinished] [--expect-plans N] FILE...

Needs the `mcap` and `mcap-protobuf-support` packages (`pip install mcap
mcap-protobuf-support jsonschema`); `jsonschema` is used when installed, otherwise a small
validator for the JSON Schema subset the logs use.

Checks: every record reads (chunk CRCs validated); every channel has a schema; every JSON
message parses and follows its channel's JSON Schema, and that schema is one Foxglove's
parser accepts (one type string per property, no $ref/anyOf/oneOf/allOf, objects with
properties, arrays with typed non-array items); every protobuf message decodes; /tf is a tree rooted at S whose
parent -> child links are the joints of the plan's /robot_description URDF (the root link's
parent is S), the /zmpath/robot entities are in link frames of that tree and every other
scene entity is in frame S; /robot_description's data is a URDF; log time == publish time
and never decreases per topic; the seven topics are there; each plan's samples count matches its summary and sit at
log_offset_s + t; for a finished file, the summary's counts match. With --allow-unfinished
a file without a footer (a killed writer) is accepted and checked up to where it ends
(`mcap recover` makes such a file whole).

Exit code 0: no problem; 1: problems (listed); 2: missing packages or bad usage.
"""

import argparse
import json
import math
import sys
import xml.etree.ElementTree as ET
from collections import Counter, defaultdict

TOPICS = {
    "/zmpath/plan": ("zmpath.Plan", "jsonschema"),
    "/zmpath/samples": ("zmpath.Sample", "jsonschema"),
    "/zmpath/scene": ("foxglove.SceneUpdate", "protobuf"),
    "/zmpath/zmp": ("foxglove.SceneUpdate", "protobuf"),
    "/tf": ("foxglove.FrameTransform", "protobuf"),
    "/zmpath/robot": ("foxglove.SceneUpdate", "protobuf"),
    "/robot_description": ("std_msgs/String", "jsonschema"),
}
ROOT_FRAME = "S"
MAX_LISTED = 30


def foxglove_lint(schema, path, problems):
    """What Foxglove's JSON Schema parser rejects."""
    for key in ("$ref", "anyOf", "oneOf", "allOf"):
        if key in schema:
            problems.append(f"schema {path}: uses {key} (Foxglove cannot parse it)")
    ty = schema.get("type")
    if not isinstance(ty, str):
        problems.append(f"schema {path}: type {ty!r} is not one type string (Foxglove cannot parse it)")
        return
    if ty == "object":
        props = schema.get("properties")
        if not isinstance(props, dict):
            problems.append(f"schema {path}: object without properties")
            return
        for name, sub in props.items():
            foxglove_lint(sub, f"{path}.{name}", problems)
    elif ty == "array":
        items = schema.get("items")
        if not isinstance(items, dict):
            problems.append(f"schema {path}: array without items")
            return
        if items.get("type") not in ("boolean", "string", "number", "integer", "object"):
            problems.append(f"schema {path}: array items of type {items.get('type')!r}")
            return
        foxglove_lint(items, f"{path}[]", problems)
    elif ty not in ("boolean", "string", "number", "integer"):
        problems.append(f"schema {path}: unsupported type {ty!r}")


def tiny_validate(schema, value, path, errors):
    """The JSON Schema subset the logs use, for when `jsonschema` is not installed."""
    ty = schema.get("type")
    checks = {
        "object": lambda v: isinstance(v, dict),
        "array": lambda v: isinstance(v, list),
        "string": lambda v: isinstance(v, str),
        "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
        "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "boolean": lambda v: isinstance(v, bool),
        "null": lambda v: v is None,
    }
    if ty is not None and not checks.get(ty, lambda v: False)(value):
        errors.append(f"{path}: {value!r} is not of type {ty!r}")
        return
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{path}: {value!r} is not one of {schema['enum']!r}")
    if "minimum" in schema and isinstance(value, (int, float)) and value < schema["minimum"]:
        errors.append(f"{path}: {value!r} is less than the minimum of {schema['minimum']!r}")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for key in schema.get("required", []):
            if key not in value:
                errors.append(f"{path}: {key!r} is a required property")
        for key, sub in value.items():
            if key in props:
                tiny_validate(props[key], sub, f"{path}.{key}", errors)
            elif schema.get("additionalProperties") is False:
                errors.append(f"{path}: additional property {key!r}")
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            errors.append(f"{path}: {len(value)} items, fewer than {schema['minItems']}")
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            errors.append(f"{path}: {len(value)} items, more than {schema['maxItems']}")
        if "items" in schema:
            for i, sub in enumerate(value):
                tiny_validate(schema["items"], sub, f"{path}[{i}]", errors)


def make_json_validator(schema):
    try:
        import jsonschema
    except ImportError:
        def validate(value):
            errors = []
            tiny_validate(schema, value, "$", errors)
            return errors
        return validate, "built-in subset validator"
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    validator = cls(schema)

    def validate(value):
        return [f"{'/'.join(map(str, e.absolute_path)) or '$'}: {e.message}" for e in validator.iter_errors(value)]

    return validate, f"jsonschema {cls.__name__}"


class PlanFrames:
    """The frames of one plan: /tf's parent of each child, the URDF's, the robot entities'."""

    def __init__(self, index):
        self.index = index
        self.tf_parent = {}
        self.urdf_parent = None  # link -> parent link (None for the root); None: no URDF
        self.entity_frames = set()

    def add_tf(self, where, parent, child, problem):
        known = self.tf_parent.setdefault(child, parent)
        if known != parent:
            problem(f"{where}: frame {child!r} has parent {parent!r}, earlier {known!r}")

    def add_urdf(self, where, text, problem):
        try:
            root = ET.fromstring(text)
        except ET.ParseError as e:
            problem(f"{where}: data is not XML: {e}")
            return
        if root.tag != "robot":
            problem(f"{where}: data is a <{root.tag}>, not a URDF <robot>")
            return
        parents = {link.get("name"): None for link in root.findall("link")}
        for joint in root.findall("joint"):
            parent, child = joint.find("parent"), joint.find("child")
            if parent is not None and child is not None:
                parents[child.get("link")] = parent.get("link")
        self.urdf_parent = parents

    def finish(self, problem):
        where = f"plan {self.index}"
        for child in self.tf_parent:
            seen, frame = set(), child
            while frame != ROOT_FRAME:
                if frame in seen or frame not in self.tf_parent:
                    problem(f"{where}: /tf frame {child!r} does not reach {ROOT_FRAME!r} ({frame!r})")
                    break
                seen.add(frame)
                frame = self.tf_parent[frame]
        if self.urdf_parent is None:
            if self.tf_parent:
                problem(f"{where}: /tf without a /robot_description")
        else:
            for child, parent in self.tf_parent.items():
                want = self.urdf_parent.get(child, "(not a URDF link)")
                if parent != (want if want is not None else ROOT_FRAME):
                    problem(f"{where}: /tf {parent!r} -> {child!r}, the URDF's parent is {want!r}")
        for frame in sorted(self.entity_frames - set(self.tf_parent)):
            problem(f"{where}: /zmpath/robot entity in frame {frame!r}, not a /tf frame")


def check_file(path, allow_unfinished, expect_plans):
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, make_reader
    from mcap_protobuf.decoder import DecoderFactory

    problems = []
    notes = []
    counts = Counter()
    last_time = {}
    json_validators = {}
    proto_decoders = {}
    factory = DecoderFactory()
    plans = {}
    samples = defaultdict(list)  # plan_index -> [(t, log_time)]
    frames = []  # PlanFrames of each plan, in file order
    finished = True

    def problem(text):
        problems.append(text)

    with open(path, "rb") as f:
        reader = NonSeekingReader(f, validate_crcs=True)
        try:
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                topic = channel.topic
                counts[topic] += 1
                where = f"{topic} #{counts[topic]}"
                if message.log_time != message.publish_time:
                    problem(f"{where}: log time {message.log_time} != publish time {message.publish_time}")
                if topic in last_time and message.log_time < last_time[topic]:
                    problem(f"{where}: log time {message.log_time} before the previous {last_time[topic]}")
                last_time[topic] = message.log_time
                if schema is None:
                    problem(f"{where}: channel has no schema")
                    continue
                if topic in TOPICS and (schema.name, schema.encoding) != TOPICS[topic]:
                    problem(f"{where}: schema {schema.name} ({schema.encoding}), expected {TOPICS[topic]}")
                if schema.encoding == "jsonschema":
                    if channel.message_encoding != "json":
                        problem(f"{where}: message encoding {channel.message_encoding!r} with a JSON schema")
                        continue
                    if schema.id not in json_validators:
                        try:
                            schema_json = json.loads(schema.data)
                            lint = []
                            foxglove_lint(schema_json, schema.name, lint)
                            problems.extend(lint)
                            json_validators[schema.id], how = make_json_validator(schema_json)
                            notes.append(f"{schema.name}: validated with {how}")
                        except Exception as e:  # noqa: BLE001 - report any schema failure
                            problem(f"{topic}: schema {schema.name} is not a usable JSON Schema: {e}")
                            json_validators[schema.id] = lambda value: []
                    try:
                        value = json.loads(message.data)
                    except ValueError as e:
                        problem(f"{where}: not JSON: {e}")
                        continue
                    for error in json_validators[schema.id](value)[:5]:
                        problem(f"{where}: {error}")
                    if topic == "/zmpath/plan" and isinstance(value, dict):
                        plans[value.get("plan_index")] = value
                        frames.append(PlanFrames(value.get("plan_index")))
                    elif topic == "/robot_description" and isinstance(value, dict) and frames:
                        if isinstance(value.get("data"), str):
                            frames[-1].add_urdf(where, value["data"], problem)
                    elif topic == "/zmpath/samples" and isinstance(value, dict):
                        samples[value.get("plan_index")].append((value.get("t"), message.log_time))
                elif schema.encoding == "protobuf":
                    if schema.id not in proto_decoders:
                        proto_decoders[schema.id] = factory.decoder_for(channel.message_encoding, schema)
                    decoder = proto_decoders[schema.id]
                    if decoder is None:
                        problem(f"{where}: no protobuf decoder for {schema.name}")
                        continue
                    try:
                        decoded = decoder(message.data)
                    except Exception as e:  # noqa: BLE001 - any decode failure is a problem
                        problem(f"{where}: does not decode as {schema.name}: {e}")
                        continue
                    check_foxglove(where, schema.name, topic, decoded, frames[-1] if frames else None, problem)
                else:
                    problem(f"{where}: unknown schema encoding {schema.encoding!r}")
        except (McapError, EOFError, ValueError, OSError) as e:
            finished = False
            text = f"file ends without a complete summary/footer after {sum(counts.values())} messages ({type(e).__name__}: {e})"
            if allow_unfinished:
                notes.append(f"unfinished: {text}; `mcap recover` rewrites it as a whole file")
            else:
                problem(text)

    for plan_frames in frames:
        plan_frames.finish(problem)
    for topic in TOPICS:
        if counts[topic] == 0:
            problem(f"topic {topic} has no messages")
    if expect_plans is not None and len(plans) != expect_plans:
        problem(f"{len(plans)} plans, expected {expect_plans}")
    for index, plan in sorted(plans.items(), key=lambda kv: (kv[0] is None, kv[0])):
        got = samples.get(index, [])
        want = plan.get("summary", {}).get("sample_count")
        if want is not None and len(got) != want and finished:
            problem(f"plan {index}: {len(got)} sample messages, summary.sample_count {want}")
        offset = plan.get("log_offset_s")
        for t, log_time in got:
            if isinstance(t, (int, float)) and isinstance(offset, (int, float)):
                if abs((offset + t) * 1e9 - log_time) > 1e3:
                    problem(f"plan {index}: sample at t = {t} logged at {log_time} ns, not log_offset_s + t")
                    break

    if finished:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        if summary is None or summary.statistics is None:
            problem("finished file without summary statistics")
        else:
            stats = summary.statistics
            if stats.message_count != sum(counts.values()):
                problem(f"summary says {stats.message_count} messages, read {sum(counts.values())}")
            for cid, n in stats.channel_message_counts.items():
                topic = summary.channels[cid].topic
                if counts[topic] != n:
                    problem(f"summary says {n} messages on {topic}, read {counts[topic]}")

    print(f"{path}: {sum(counts.values())} messages, {len(plans)} plans{'' if finished else ' (unfinished)'}")
    for topic, n in sorted(counts.items()):
        print(f"  {topic}: {n}")
    for note in notes:
        print(f"  note: {note}")
    return problems


def check_foxglove(where, name, topic, msg, plan_frames, problem):
    if name == "foxglove.FrameTransform":
        parent, child = msg.parent_frame_id, msg.child_frame_id
        if not parent or not child or parent == child:
            problem(f"{where}: frames {parent!r} -> {child!r}")
        elif plan_frames is None:
            problem(f"{where}: /tf before any /zmpath/plan")
        else:
            plan_frames.add_tf(where, parent, child, problem)
        r = msg.rotation
        if abs(math.sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w) - 1.0) > 1e-6:
            problem(f"{where}: rotation is not a unit quaternion")
    elif name == "foxglove.SceneUpdate":
        for e in msg.entities:
            if topic == "/zmpath/robot" and plan_frames is not None:
                plan_frames.entity_frames.add(e.frame_id)
            elif e.frame_id != ROOT_FRAME:
                problem(f"{where}: entity {e.id!r} in frame {e.frame_id!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--allow-unfinished", action="store_true",
                    help="accept a file without footer (a killed writer) and check what it holds")
    ap.add_argument("--expect-plans", type=int, help="number of /zmpath/plan messages expected")
    args = ap.parse_args()
    try:
        import mcap.reader  # noqa: F401
        import mcap_protobuf.decoder  # noqa: F401
    except ImportError as e:
        print(f"validate_mcap.py: {e}; pip install mcap mcap-protobuf-support jsonschema", file=sys.stderr)
        return 2
    failed = False
    for path in args.files:
        try:
            problems = check_file(path, args.allow_unfinished, args.expect_plans)
        except OSError as e:
            problems = [f"cannot read: {e}"]
        for p in problems[:MAX_LISTED]:
            print(f"  PROBLEM: {p}")
        if len(problems) > MAX_LISTED:
            print(f"  ... and {len(problems) - MAX_LISTED} more problems")
        print(f"  {'FAIL' if problems else 'OK'}: {len(problems)} problems")
        failed |= bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
