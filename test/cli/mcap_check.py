#!/usr/bin/env python3
"""Check an MCAP recording of arrest-replay/arrest-listen --mcap with the official `mcap` reader
(PyPI) and an independent walk over the raw records (layouts of the MCAP specification).

usage: mcap_check.py FILE.mcap [--jsonl STDOUT.jsonl] [--trace TRACE.csv] [--estimates N]
                     [--sweeps N] [--min-chunks N] [--same-as OTHER.mcap CHANNEL]

Checks, each failing with a message (exit 1):
  * the reader (validate_crcs=True) reads every record; chunk CRCs and the data-section CRC
    match (the reader checks them, and so does this script with zlib); the footer's summary CRC
    matches (the reader does not check that one);
  * the summary: schemas and channels repeat the data section's, Statistics counts every
    message, channel and chunk, and its times are the messages' extremes; every Chunk Index
    points at its Chunk and at Message Index records whose entries point at the messages of that
    chunk, with their log times; Summary Offset records delimit the summary's groups exactly;
  * the schemas are JSON Schemas of the kind Foxglove's parser accepts (object root, one type per
    property: boolean, string, number, integer, object, array of those), and every message is an
    object with exactly the schema's properties, of those types (null only for a number: NaN);
  * --jsonl: every estimate equals the tool's stdout row, field by field (stdout's digits);
  * --trace: every sweep's per-bin counts and RSSI sums equal those computed here from the trace;
  * --same-as: the messages of CHANNEL (a topic) are byte for byte those of OTHER.mcap.
"""
import json
import struct
import sys
import zlib

from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

MAGIC = b"\x89MCAP0\r\n"
OP = {"header": 1, "footer": 2, "schema": 3, "channel": 4, "message": 5, "chunk": 6,
      "message_index": 7, "chunk_index": 8, "statistics": 11, "summary_offset": 14,
      "data_end": 15}
FOXGLOVE_TYPES = {"boolean", "string", "number", "integer", "object", "array"}
# stdout (arrest-replay --format jsonl) key -> Estimate field
STDOUT_FIELDS = {"sweep": "sweep_id", "t_s": "t_s", "n_valid": "n_valid", "d_obs_m": "d_obs_m",
                 "aoa_obs_deg": "aoa_obs_deg", "d_est_m": "d_post_m",
                 "aoa_est_deg": "theta_post_deg", "v_rel_est_mps": "v_rel_post_mps",
                 "v_l_est_mps": "v_l_est_mps", "turn_deg": "turn_deg",
                 "v_f_cmd_mps": "v_f_cmd_mps", "n_clusters": "n_clusters",
                 "mean_cluster_deg": "mean_cluster_deg", "mean_gap_deg": "mean_gap_deg",
                 "contrast": "contrast", "margin": "margin", "flags": "flags",
                 "obs_err": "obs_err", "err_d_m": "err_d_m", "err_aoa_deg": "err_aoa_deg",
                 "err_v_l_mps": "err_v_l_mps"}


class Fail(Exception):
    pass


def need(cond, what):
    if not cond:
        raise Fail(what)


def records(buf, start, end):
    """(offset, opcode, body) of the records in buf[start:end]."""
    out, off = [], start
    while off < end:
        need(off + 9 <= end, "record header past the end at %d" % off)
        op = buf[off]
        (length,) = struct.unpack_from("<Q", buf, off + 1)
        need(off + 9 + length <= end, "record at %d runs past its section" % off)
        out.append((off, op, buf[off + 9:off + 9 + length]))
        off += 9 + length
    return out


def raw_walk(buf):
    """The top-level records, checked against the file structure; returns facts for later."""
    need(buf[:8] == MAGIC and buf[-8:] == MAGIC, "magic bytes missing at start or end")
    footer_off = len(buf) - 8 - 29
    need(buf[footer_off] == OP["footer"], "no Footer before the closing magic")
    summary_start, offsets_start, summary_crc = struct.unpack_from("<QQI", buf, footer_off + 9)
    recs = records(buf, 8, footer_off)
    need(recs[0][1] == OP["header"], "first record is not the Header")
    ends = [r for r in recs if r[1] == OP["data_end"]]
    need(len(ends) == 1, "one Data End record expected, %d found" % len(ends))
    de_off = ends[0][0]
    need(summary_start == de_off + 9 + len(ends[0][2]), "summary_start is not after Data End")
    (data_crc,) = struct.unpack_from("<I", ends[0][2], 0)
    need(data_crc == zlib.crc32(buf[:de_off]), "data section CRC mismatch")
    need(summary_crc == zlib.crc32(buf[summary_start:footer_off + 25]), "summary CRC mismatch")
    data = [r for r in recs if r[0] < de_off]
    summary = [r for r in recs if r[0] >= summary_start]
    need(all(r[1] != OP["summary_offset"] for r in summary if r[0] < offsets_start) and
         all(r[1] == OP["summary_offset"] for r in summary if r[0] >= offsets_start),
         "Summary Offset records not last in the summary, or summary_offset_start wrong")
    for off, _, body in (r for r in summary if r[1] == OP["summary_offset"]):
        group_op, g_start, g_len = struct.unpack_from("<BQQ", body, 0)
        group = [r for r in summary if g_start <= r[0] < g_start + g_len]
        need(group and all(r[1] == group_op for r in group) and
             group[-1][0] + 9 + len(group[-1][2]) == g_start + g_len,
             "Summary Offset at %d does not delimit its group of opcode %d" % (off, group_op))
        need(len(group) == sum(1 for r in summary if r[1] == group_op),
             "Summary Offset group %d misses some records" % group_op)
    return {"data": data, "summary": summary}


def check_chunks(buf, summ, log_times):
    stats = summ.statistics
    need(stats.chunk_count == len(summ.chunk_indexes) and stats.chunk_count >= 1,
         "Statistics chunk_count %d, %d Chunk Index records" % (stats.chunk_count,
                                                                len(summ.chunk_indexes)))
    entries = 0
    for ci in summ.chunk_indexes:
        off = ci.chunk_start_offset
        need(buf[off] == OP["chunk"], "Chunk Index points at opcode %d" % buf[off])
        (length,) = struct.unpack_from("<Q", buf, off + 1)
        need(9 + length == ci.chunk_length, "chunk_length mismatch at %d" % off)
        t0, t1, usize, ucrc, clen = struct.unpack_from("<QQQII", buf, off + 9)
        need(clen == 0, "compressed chunk not expected")
        (rlen,) = struct.unpack_from("<Q", buf, off + 9 + 32)
        data = buf[off + 9 + 40:off + 9 + 40 + rlen]
        need(ucrc == zlib.crc32(data) and usize == rlen == ci.uncompressed_size ==
             ci.compressed_size, "chunk at %d: CRC or sizes wrong" % off)
        need((t0, t1) == (ci.message_start_time, ci.message_end_time),
             "chunk at %d: times differ from its index" % off)
        inner = {o - (off + 49): (op, body) for o, op, body in records(buf, off + 49, off + 49 + rlen)}
        msgs = {o: v for o, v in inner.items() if v[0] == OP["message"]}
        need(msgs and min(struct.unpack_from("<Q", b, 6)[0] for _, b in msgs.values()) == t0 and
             max(struct.unpack_from("<Q", b, 6)[0] for _, b in msgs.values()) == t1,
             "chunk at %d: message times are not its start/end" % off)
        mi_total, seen = 0, 0
        need(min(ci.message_index_offsets.values()) == off + ci.chunk_length,
             "Message Index records do not follow their chunk")
        for ch, mi_off in ci.message_index_offsets.items():
            need(buf[mi_off] == OP["message_index"], "message index offset is not a Message Index")
            (milen,) = struct.unpack_from("<Q", buf, mi_off + 1)
            mi_total += 9 + milen
            mch, n = struct.unpack_from("<HI", buf, mi_off + 9)
            need(mch == ch and n % 16 == 0, "Message Index of channel %d malformed" % ch)
            for k in range(n // 16):
                t, o = struct.unpack_from("<QQ", buf, mi_off + 15 + 16 * k)
                need(o in msgs, "index entry points at no message (offset %d)" % o)
                mc, _, lt = struct.unpack_from("<HIQ", msgs[o][1], 0)
                need(mc == ch and lt == t, "index entry disagrees with its message")
                seen += 1
        need(mi_total == ci.message_index_length, "message_index_length mismatch")
        need(seen == len(msgs), "chunk at %d: %d messages, %d indexed" % (off, len(msgs), seen))
        entries += seen
    need(entries == stats.message_count == len(log_times), "messages %d, indexed %d, "
         "statistics %d" % (len(log_times), entries, stats.message_count))
    need(stats.message_start_time == min(log_times) and stats.message_end_time == max(log_times),
         "Statistics times are not the messages' extremes")


def check_schema(schema):
    doc = json.loads(schema.data)
    need(schema.encoding == "jsonschema" and doc.get("type") == "object", "schema root")
    for name, prop in doc["properties"].items():
        need(isinstance(prop.get("type"), str) and prop["type"] in FOXGLOVE_TYPES,
             "%s.%s: type %r is not one Foxglove reads" % (schema.name, name, prop.get("type")))
        if prop["type"] == "array":
            need(prop["items"].get("type") in FOXGLOVE_TYPES - {"array"}, "array item type")
    need(set(doc["required"]) == set(doc["properties"]), "every property is required")
    return doc


def check_value(doc, msg, where):
    need(isinstance(msg, dict) and set(msg) == set(doc["properties"]),
         "%s: keys differ from the schema's: %s" % (where, set(msg) ^ set(doc["properties"])))
    for name, prop in doc["properties"].items():
        v, t = msg[name], prop["type"]
        items = v if t == "array" else [v]
        it = prop["items"]["type"] if t == "array" else t
        if t == "array":
            need(isinstance(v, list) and prop["minItems"] <= len(v) <= prop["maxItems"],
                 "%s.%s: array length" % (where, name))
        for x in items:
            ok = (isinstance(x, int) and not isinstance(x, bool)) if it == "integer" else \
                (x is None or (isinstance(x, (int, float)) and not isinstance(x, bool)))
            need(ok, "%s.%s: %r is not %s" % (where, name, x, it))


def same_real(stdout_v, v):
    """stdout printed %.9g (float reals, t_s, errors) or %.17g (double reals)."""
    if stdout_v is None:
        return v is None
    return v is not None and (float(stdout_v) == v or float("%.9g" % v) == float(stdout_v))


def check_stdout(estimates, path):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    need(len(rows) == len(estimates), "stdout %d rows, MCAP %d estimates" % (len(rows),
                                                                              len(estimates)))
    common = [k for k in STDOUT_FIELDS if k in rows[0]]
    need(len(common) >= 18, "stdout rows share only %d fields" % len(common))
    for row, est in zip(rows, estimates):
        for k in common:
            need(same_real(row[k], est[STDOUT_FIELDS[k]]),
                 "sweep %s: %s stdout %r, MCAP %r" % (row["sweep"], k, row[k],
                                                       est[STDOUT_FIELDS[k]]))
    return len(common)


def trace_bins(path, n_bins, first, step):
    """sweep id -> (counts, sums) from the trace's rows."""
    out, cols = {}, None
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f = line.strip().split(",")
        if cols is None:
            cols = {name: i for i, name in enumerate(f)}
            continue
        sweep = int(f[cols["sweep"]])
        k = int(round((float(f[cols["angle_deg"]]) - first) / step)) % n_bins
        c, s = out.setdefault(sweep, ([0] * n_bins, [0] * n_bins))
        c[k] += 1
        s[k] += int(f[cols["rssi_dbm"]])
    return out


def check_trace(sweeps, path):
    s0 = sweeps[0]
    bins = trace_bins(path, s0["n_bins"], s0["first_bin_deg"], s0["bin_step_deg"])
    for s in sweeps:
        need(s["sweep_id"] in bins, "sweep %d is not in the trace" % s["sweep_id"])
        c, t = bins[s["sweep_id"]]
        need(s["count"] == c and s["rssi_sum_dbm"] == t, "sweep %d: bins differ from the "
             "trace's" % s["sweep_id"])
        need(s["n_samples"] == sum(c) and s["n_valid"] == sum(1 for x in c if x),
             "sweep %d: n_samples/n_valid" % s["sweep_id"])
        need(all((x is None) if n == 0 else x == tot / n
                 for x, n, tot in zip(s["rssi_dbm"], c, t)), "sweep %d: rssi_dbm" % s["sweep_id"])


def main(argv):
    opts, k = {}, 2
    path = argv[1]
    while k < len(argv):
        if argv[k] == "--same-as":
            opts["same"] = (argv[k + 1], argv[k + 2])
            k += 3
        else:
            opts[argv[k][2:]] = argv[k + 1]
            k += 2
    buf = open(path, "rb").read()
    raw = raw_walk(buf)
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summ = reader.get_summary()
        msgs = [(ch.topic, m) for _, ch, m in reader.iter_messages(log_time_order=False)]
    with open(path, "rb") as f:  # every record through the stream reader, CRCs checked
        n_records = sum(1 for _ in StreamReader(f, validate_crcs=True).records)
    data_schemas = [r for r in raw["data"] if r[1] == OP["schema"]]
    data_channels = [r for r in raw["data"] if r[1] == OP["channel"]]
    sum_schemas = [r for r in raw["summary"] if r[1] == OP["schema"]]
    sum_channels = [r for r in raw["summary"] if r[1] == OP["channel"]]
    need([b for _, _, b in data_schemas] == [b for _, _, b in sum_schemas] and
         [b for _, _, b in data_channels] == [b for _, _, b in sum_channels],
         "summary schemas/channels differ from the data section's")
    need(len(summ.schemas) == 2 and len(summ.channels) == 2, "two schemas and two channels")
    stats = summ.statistics
    need(stats.schema_count == 2 and stats.channel_count == 2, "Statistics schema/channel count")
    docs = {}
    for ch in summ.channels.values():
        need(ch.message_encoding == "json" and ch.schema_id in summ.schemas, "channel %s" % ch.topic)
        docs[ch.topic] = check_schema(summ.schemas[ch.schema_id])
    by_topic = {}
    for topic, m in msgs:
        by_topic.setdefault(topic, []).append(m)
    for ch in summ.channels.values():
        need(stats.channel_message_counts.get(ch.id, 0) == len(by_topic.get(ch.topic, [])),
             "Statistics count of %s" % ch.topic)
        for seq, m in enumerate(by_topic.get(ch.topic, [])):
            v = json.loads(m.data)
            check_value(docs[ch.topic], v, "%s #%d" % (ch.topic, seq))
            need(m.sequence == seq and m.log_time == m.publish_time == max(v["t_ns"], 0) and
                 v["t_ns"] == round(v["t_s"] * 1e9), "%s #%d: sequence or times" % (ch.topic, seq))
    check_chunks(buf, summ, [m.log_time for _, m in msgs])
    est = [json.loads(m.data) for m in by_topic.get("/arrest/estimate", [])]
    swp = [json.loads(m.data) for m in by_topic.get("/arrest/sweep", [])]
    for key, got in (("estimates", est), ("sweeps", swp)):
        need(key not in opts or int(opts[key]) == len(got), "%s: %d, expected %s" %
             (key, len(got), opts.get(key)))
    need(len(summ.chunk_indexes) >= int(opts.get("min-chunks", 1)), "fewer chunks than asked")
    line = "mcap_check: %s: %d records, %d estimates, %d sweeps, %d chunks, CRCs and indexes " \
        "ok" % (path, n_records, len(est), len(swp), len(summ.chunk_indexes))
    if "jsonl" in opts:
        line += ", %d stdout fields equal" % check_stdout(est, opts["jsonl"])
    if "trace" in opts:
        check_trace(swp, opts["trace"])
        line += ", sweeps equal the trace's bins"
    if "same" in opts:
        other, topic = opts["same"]
        with open(other, "rb") as f:
            theirs = [m.data for _, ch, m in make_reader(f).iter_messages() if ch.topic == topic]
        mine = [m.data for m in by_topic.get(topic, [])]
        need(mine == theirs and mine, "%s: messages differ from %s's" % (topic, other))
        line += ", %s equal to %s's" % (topic, other)
    print(line)


if __name__ == "__main__":
    try:
        main(sys.argv)
    except Fail as e:
        print("mcap_check: %s: %s" % (sys.argv[1], e), file=sys.stderr)
        sys.exit(1)
