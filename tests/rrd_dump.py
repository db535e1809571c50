"""Prints a Rerun recording (.rrd) as one JSON object, for the tests to read
back what `travlab train --rrd` and `travlab infer --rrd` wrote:
{"recordings": [{"entity", "static", "timelines": {name: [values]},
"components": {name: [row, ...]}}, ...]} (one entry a chunk; the
blueprint's chunks under "blueprints")."""

import json
import sys

import pyarrow as pa
import rerun.experimental as rx

SKIP = {"rerun.controls.RowId", "log_time"}


def rows(column: pa.Array) -> list:
    if pa.types.is_timestamp(column.type) or pa.types.is_duration(column.type):
        column = column.cast(pa.int64())
    return column.to_pylist()


def chunk_json(chunk) -> dict:
    batch = chunk.to_record_batch()
    timelines = set(chunk.timeline_names)
    out = {"entity": str(chunk.entity_path), "static": bool(chunk.is_static),
           "timelines": {}, "components": {}}
    for name, column in zip(batch.schema.names, batch.columns):
        if name in SKIP:
            continue
        key = "timelines" if name in timelines else "components"
        out[key][name] = rows(column)
    return out


def dump(path: str) -> dict:
    reader = rx.RrdReader(path)
    out = {}
    for key, stores in (("recordings", reader.recordings()), ("blueprints", reader.blueprints())):
        out[key] = [chunk_json(c) for store in stores for c in reader.stream(store=store).to_chunks()]
    return out


if __name__ == "__main__":
    json.dump(dump(sys.argv[1]), sys.stdout)
