"""test_ros2.py: arrest-replay --ros2 seen by an independent DDS implementation (the PyPI
cyclonedds binding, its own libddsc) with types derived from ros2/arrest_msgs/msg/*.msg by the
rosidl mapping (ros2_msg.py), never from the IDL the tools are built from.

Usage (inside the private network namespace: test_ros2.sh starts it there):
    python test_ros2.py BINDIR ROOT
Checks:
  1. msg/arrest_msgs.idl is, token for token (comments aside), the IDL rosidl derives from the
     .msg files; the .msg fields are those of msg/arrest.idl in the same order (same messages).
  2. Default ROS 2 QoS: readers of the .msg-derived types on rt/arrest/estimate and
     rt/arrest/sweep receive every estimate and sweep of a replay; each estimate's values,
     printed as arrest-replay prints them, equal its stdout row; the writers announce
     reliable / volatile / keep-last 10, no key, the mangled type names; `cyclonedds ls` lists
     the topics with those type names; `cyclonedds typeof` gives, field by field (name, type,
     order, array bound), the .msg-derived type, @final, without @key.
  3. --ros2-namespace robots/r7 --qos sensor --robot-id 7: topic rt/robots/r7/arrest/estimate,
     best effort / keep-last 5, robot_id 7 as a field, received rows equal stdout rows.
Prints one line per failure and "N passed, M failed"; exit status 1 if any failed.
"""

import csv
import io
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros2_msg  # noqa: E402

from cyclonedds.builtin import BuiltinTopicDcpsPublication  # noqa: E402
from cyclonedds.builtin import BuiltinDataReader  # noqa: E402
from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

BIN, ROOT = sys.argv[1], sys.argv[2]
PKG = 'arrest_msgs'
TRACE = os.path.join(ROOT, 'traces', 'office-track.csv')
CAL = ['--eta', '2', '--pref', '-40']
CLI = os.path.join(os.path.dirname(sys.executable), 'cyclonedds')
RESULTS = {'pass': 0, 'fail': 0}


def check(cond, what):
    if cond:
        RESULTS['pass'] += 1
    else:
        RESULTS['fail'] += 1
        print('FAIL: test_ros2: ' + what)
    return cond


def derived():
    msgs = []
    for name in ('Estimate', 'Sweep'):
        c, f = ros2_msg.parse_msg(os.path.join(ROOT, 'ros2', PKG, 'msg', name + '.msg'))
        msgs.append((name, c, f))
    return msgs


def check_idl(msgs):
    with open(os.path.join(ROOT, 'msg', 'arrest_msgs.idl')) as f:
        committed = ros2_msg.idl_tokens(f.read())
    want = ros2_msg.idl_tokens(ros2_msg.dds_idl(PKG, msgs))
    check(committed == want, 'msg/arrest_msgs.idl differs from the IDL rosidl derives from the '
          '.msg files: first difference at token %d' % next(
              (i for i, (a, b) in enumerate(zip(committed, want)) if a != b),
              min(len(committed), len(want))))
    with open(os.path.join(ROOT, 'msg', 'arrest.idl')) as f:
        text = re.sub(r'/\*.*?\*/', ' ', f.read(), flags=re.S)
    for name, _, fields in msgs:
        body = text[text.index('struct %s {' % name):]
        body = body[body.index('{') + 1:body.index('};')]
        native = [re.sub(r'\[.*', '', d.split()[-1]) for d in body.split(';') if d.strip()]
        check(native == [f[0] for f in fields], '%s.msg and msg/arrest.idl %s: fields differ: %s'
              % (name, name, sorted(set(native) ^ {f[0] for f in fields})))


def reader(dp, topic, typ, best_effort=False, depth=None):
    t = Topic(dp, topic, typ)
    rel = (Policy.Reliability.BestEffort if best_effort
           else Policy.Reliability.Reliable(duration(seconds=10)))
    hist = Policy.History.KeepAll if depth is None else Policy.History.KeepLast(depth)
    return DataReader(dp, t, qos=Qos(rel, hist))


def replay(args):
    return subprocess.Popen([os.path.join(BIN, 'arrest-replay')] + CAL + args + [TRACE],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def take_until(readers, want, seconds):
    """Take from each reader until it has want[i] samples or seconds passed (bounded)."""
    got = [[] for _ in readers]
    end = time.monotonic() + seconds
    while time.monotonic() < end and any(len(g) < w for g, w in zip(got, want)):
        for g, r in zip(got, readers):
            g.extend(s for s in r.take(N=256) if hasattr(s, 'sweep_id'))
        time.sleep(0.02)
    return got


def fmt(v, prec):
    return '' if isinstance(v, float) and math.isnan(v) else '%.*g' % (prec, v)


# CSV column of arrest-replay's stdout -> (Estimate field, printf precision: None = integer,
# 'R' = the build's real type, a number = fixed)
COLUMNS = [('sweep', 'sweep_id', None), ('t_s', 't_s', 9), ('n_valid', 'n_valid', None),
           ('d_obs_m', 'd_obs_m', 'R'), ('aoa_obs_deg', 'aoa_obs_deg', 'R'),
           ('d_est_m', 'd_post_m', 'R'), ('aoa_est_deg', 'theta_post_deg', 'R'),
           ('v_rel_est_mps', 'v_rel_post_mps', 'R'), ('v_l_est_mps', 'v_l_est_mps', 'R'),
           ('turn_deg', 'turn_deg', 'R'), ('v_f_cmd_mps', 'v_f_cmd_mps', 'R'),
           ('n_clusters', 'n_clusters', None), ('mean_cluster_deg', 'mean_cluster_deg', 'R'),
           ('mean_gap_deg', 'mean_gap_deg', 'R'), ('contrast', 'contrast', 'R'),
           ('margin', 'margin', 'R'), ('flags', 'flags', None), ('obs_err', 'obs_err', None),
           ('err_d_m', 'err_d_m', 9), ('err_aoa_deg', 'err_aoa_deg', 9),
           ('err_v_l_mps', 'err_v_l_mps', 9)]


def as_printed(sample, header, real_prec):
    out = []
    for col in header:
        spec = next((c for c in COLUMNS if c[0] == col), None)
        if spec is None:
            return None  # a column this test does not know: fail below
        v = getattr(sample, spec[1])
        out.append(str(v) if spec[2] is None else fmt(v, real_prec if spec[2] == 'R'
                                                      else spec[2]))
    return out


def compare_rows(label, samples, stdout, real_prec, every):
    rows = list(csv.reader(io.StringIO(stdout)))
    header, rows = rows[0], rows[1:]
    by_sweep = {r[0]: r for r in rows}
    check(not every or len(samples) == len(rows),
          '%s: %d estimates received, %d printed' % (label, len(samples), len(rows)))
    check(len(samples) > 0, '%s: no estimate received' % label)
    bad = 0
    for s in samples:
        mine = as_printed(s, header, real_prec)
        if mine is None or by_sweep.get(str(s.sweep_id)) != mine:
            bad += 1
            if bad <= 3:
                print('  %s: sweep %d: received %s, printed %s' % (
                    label, s.sweep_id, mine, by_sweep.get(str(s.sweep_id))))
    check(bad == 0, '%s: %d of %d estimates differ from stdout' % (label, bad, len(samples)))
    check(len({s.sweep_id for s in samples}) == len(samples), '%s: duplicates' % label)
    return len(samples), len(rows), len(header) * len(samples)


def publications(dp, seconds=3.0):
    rd = BuiltinDataReader(dp, BuiltinTopicDcpsPublication)
    pubs, end = {}, time.monotonic() + seconds
    while time.monotonic() < end:
        for p in rd.take(N=64):
            if isinstance(p.topic_name, str) and p.topic_name.startswith('rt/'):
                pubs[p.topic_name] = p
        time.sleep(0.05)
    return pubs


def typeof_fields(topic):
    """Fields of the type cyclonedds typeof reconstructs from the writer's XTypes data."""
    out = subprocess.run([CLI, 'typeof', topic, '--suppress-progress-bar', '--color', 'none'],
                         capture_output=True, text=True, timeout=30).stdout
    struct = re.search(r'((?:@\w+\s+)*)struct\s+(\w+)\s*\{(.*?)\};', out, re.S)
    if not struct:
        return None, None, out
    fields = []
    for decl in struct.group(3).split(';'):
        d = decl.strip()
        if not d:
            continue
        m = re.match(r'(@key\s+)?(.+?)\s+(\w+)(\[(\d+)\])?$', d)
        base = {'bool': 'boolean', 'int32': 'long', 'int64': 'long long',
                'float64': 'double'}.get(m.group(2), m.group(2))
        fields.append((m.group(3), base, 'array' if m.group(4) else 'scalar',
                       int(m.group(5)) if m.group(5) else None, bool(m.group(1))))
    return struct.group(1) + struct.group(2), fields, out


def check_typeof(topic, name, fields):
    head, got, raw = typeof_fields(topic)
    if not check(got is not None, 'cyclonedds typeof %s: no struct in: %s' % (topic, raw[:300])):
        return
    check(head.split()[-1] == name + '_' and '@final' in head and 'module dds_' in raw
          and 'module %s' % PKG in raw, 'typeof %s: %s not final %s::msg::dds_::%s_'
          % (topic, head, PKG, name))
    check(not any(f[4] for f in got), 'typeof %s: a field is a key' % topic)
    check([f[:4] for f in got] == list(fields), 'typeof %s: fields differ from %s.msg: %s' % (
        topic, name, [(a, b) for a, b in zip([f[:4] for f in got], fields) if a != b][:3]))


def run_default(dp, est_t, sw_t, msgs, real_prec):
    """--ros2 --publish-sweeps with ROS 2's default QoS."""
    r_est = reader(dp, 'rt/arrest/estimate', est_t)
    r_sw = reader(dp, 'rt/arrest/sweep', sw_t)
    p = replay(['--ros2', '--publish-sweeps', '--rate', '40', '--wait-readers', '1',
                '--wait-timeout', '20', '--linger', '8'])
    est, sw = take_until([r_est, r_sw], [80, 80], 40)
    pubs = publications(dp)
    ls = subprocess.run([CLI, 'ls', '--suppress-progress-bar', '--color', 'none'],
                        capture_output=True, text=True, timeout=30).stdout
    for name, _, fields in msgs:
        check_typeof('rt/arrest/' + name.lower(), name, fields)
    out, err = p.communicate(timeout=60)
    check(p.returncode == 0, 'arrest-replay --ros2 exited %d: %s' % (p.returncode, err[-300:]))
    n, rows, values = compare_rows('--ros2 default QoS', est, out, real_prec, True)
    check(len(sw) == rows and [s.sweep_id for s in sw] == [s.sweep_id for s in est],
          '--ros2 sweeps: %d received, ids differ from the estimates\'' % len(sw))
    check(all(s.n_bins == 200 and sum(1 for c in s.count if c > 0) == s.n_valid for s in sw),
          '--ros2 sweeps: n_valid disagrees with the counts')
    for topic, tname in (('rt/arrest/estimate', 'Estimate_'), ('rt/arrest/sweep', 'Sweep_')):
        pub = pubs.get(topic)
        if not check(pub is not None, 'no publication of %s discovered' % topic):
            continue
        q = pub.qos
        check(pub.type_name == '%s::msg::dds_::%s' % (PKG, tname),
              '%s: type name %s' % (topic, pub.type_name))
        check(str(q[Policy.Reliability]).startswith('Policy.Reliability.Reliable(')
              and str(q[Policy.Durability]) == 'Policy.Durability.Volatile'
              and str(q[Policy.History]) == 'Policy.History.KeepLast(depth=10)',
              '%s: QoS is not reliable/volatile/keep-last 10: %s' % (topic, q))
        check(topic in ls and pub.type_name in ls,
              'cyclonedds ls does not list %s with %s' % (topic, pub.type_name))
    return n, values


def run_sensor(dp, est_t, real_prec):
    topic = 'rt/robots/r7/arrest/estimate'
    r = reader(dp, topic, est_t, best_effort=True)
    p = replay(['--ros2-namespace', 'robots/r7', '--qos', 'sensor', '--robot-id', '7',
                '--rate', '40', '--wait-readers', '1', '--wait-timeout', '20', '--linger', '3'])
    est = take_until([r], [80], 40)[0]
    pubs = publications(dp)
    out, err = p.communicate(timeout=60)
    check(p.returncode == 0, 'arrest-replay --qos sensor exited %d: %s' % (p.returncode, err))
    compare_rows('--qos sensor', est, out, real_prec, False)
    check(all(s.robot_id == 7 for s in est), '--robot-id 7: robot_id field not 7')
    pub = pubs.get(topic)
    if check(pub is not None, 'no publication of %s discovered' % topic):
        q = pub.qos
        check(str(q[Policy.Reliability]) == 'Policy.Reliability.BestEffort'
              and str(q[Policy.History]) == 'Policy.History.KeepLast(depth=5)',
              '--qos sensor: QoS is not best effort/keep-last 5: %s' % q)
    return len(est)


def main():
    msgs = derived()
    check_idl(msgs)
    version = subprocess.run([os.path.join(BIN, 'arrest-replay'), '--version'],
                             capture_output=True, text=True).stdout
    real_prec = 17 if 'double arrest_real_t' in version else 9
    est_t = ros2_msg.python_type(PKG, 'Estimate', msgs[0][2])
    sw_t = ros2_msg.python_type(PKG, 'Sweep', msgs[1][2])
    dp = DomainParticipant(0)
    n, values = run_default(dp, est_t, sw_t, msgs, real_prec)
    m = run_sensor(dp, est_t, real_prec)
    print('test_ros2: default QoS: %d estimates (%d printed values) equal to stdout; --qos '
          'sensor: %d of 80 received' % (n, values, m))
    print('%d passed, %d failed' % (RESULTS['pass'], RESULTS['fail']))
    return 1 if RESULTS['fail'] else 0


if __name__ == '__main__':
    sys.exit(main())
