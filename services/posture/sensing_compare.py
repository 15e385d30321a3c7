# Compares a replayed session's arm/posture and arm/coactivation (CSV from sensing_probe) with
# the session's truth.csv: FK positions of the published q vs the true q, p per truth level.
# Usage: sensing_compare.py RUN_DIR SESSION_DIR   (docs/services-sensing.md)
import csv, math, sys
run, sess = sys.argv[1], sys.argv[2]
lu, ll, lh = 0.30410999999999999, 0.23870999999999998, 0.088289999999999993
def mm(A, B): return [[sum(A[i][k]*B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]
def T(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return [[ct, -st*ca, st*sa, a*ct],[st, ct*ca, -ct*sa, a*st],[0, sa, ca, d],[0,0,0,1]]
rows = [(0,0,90),(0,0,-90),(lu,0,90),(0,0,-90),(ll,0,90),(0,0,-90),(0,lh,180)]
def fk(q):
    M = T(-math.pi/2, 0, 0, -math.pi/2); o = []
    for qi, (d, a, al) in zip(q, rows):
        M = mm(M, T(qi, d, a, math.radians(al))); o.append([M[0][3], M[1][3], M[2][3]])
    return o[2], o[4], o[6]
def dist(a, b): return math.sqrt(sum((x-y)**2 for x, y in zip(a, b)))
truth = {round(float(r['t'])*100): r for r in csv.DictReader(open(sess + '/truth.csv'))}
start = 1700000000000000000
errs = [[], [], [], []]; n = nvalid = 0; first_valid = None
for r in csv.DictReader(open(run + '/posture.csv')):
    n += 1
    t = (int(r['stamp_ns']) - start) / 1e9
    if r['valid'] != '1': continue
    nvalid += 1
    if first_valid is None: first_valid = t
    tr = truth.get(round(t*100))
    if tr is None: continue
    e, w, p = fk([float(tr['q%d' % i]) for i in range(1, 8)])
    e2, w2, p2 = fk([float(r['q%d' % i]) for i in range(1, 8)])
    for i, v in enumerate([dist(e2, e), dist(w2, w), dist(p2, p), dist([float(r['ex']), float(r['ey']), float(r['ez'])], e)]):
        errs[i].append(v)
print(f"postures: {n} messages, {nvalid} valid, first valid at t = {first_valid} s")
for i, name in enumerate(['elbow FK(q)', 'wrist FK(q)', 'palm FK(q)', 'elbow msg']):
    v = errs[i]
    print(f"  {name}: rms {1000*math.sqrt(sum(x*x for x in v)/len(v)):.2f} mm, max {1000*max(v):.2f} mm")
co = list(csv.DictReader(open(run + '/coactivation.csv')))
print(f"coactivation: {len(co)} messages, {sum(r['valid']=='1' for r in co)} valid, first stamp t = {(int(co[0]['stamp_ns'])-start)/1e9} s")
by = {}
for r in co:
    if r['valid'] != '1': continue
    t = (int(r['stamp_ns']) - start) / 1e9
    tr = truth.get(round(t*100))
    if tr is None: continue
    by.setdefault(tr['level'], []).append((float(r['p']), float(tr['p']), int(r['level'])))
for lv, v in sorted(by.items()):
    ps = sorted(x[0] for x in v); cnt = [sum(1 for x in v if x[2] == k) for k in range(3)]
    print(f"  truth level {lv} (truth p {sum(x[1] for x in v)/len(v):.2f}): published p mean {sum(ps)/len(ps):.3f}, median {ps[len(ps)//2]:.3f}, published level counts low/mid/high {cnt}, n {len(v)}")
