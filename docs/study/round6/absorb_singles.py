import sys; sys.path.insert(0,'/tmp/study')
exec(open('split_variants.py').read().split("D={}")[0])
import collections
data=pickle.load(open('/tmp/study/cache2.pkl','rb'))
def absorb(lab,R,how='min'):
    lab=lab.copy()
    while True:
        cnt=collections.Counter(lab); singles=[g for g,c in cnt.items() if c==1]
        if not singles or len(cnt)<=1: return lab
        g=singles[0]; i=np.where(lab==g)[0][0]
        best=None
        for h in cnt:
            if h==g: continue
            jj=np.where(lab==h)[0]
            v=np.min(R[i,jj]) if how=='min' else np.mean(np.sort(R[i,jj])[:3])
            if best is None or v<best[0]: best=(v,h)
        lab[i]=best[1]
res=collections.defaultdict(list)
for t in data:
    R,_=ranges(dist_series(t['P']))
    lab,k=spectral(range_affinity(R)); lab=gap_split2(lab,R,c=3)
    a=absorb(lab,R)
    b=score(t,lab); c=score(t,a)
    res[t['group']].append((b,c))
    if abs(b-c)>1e-9: print('%-6s %-34s %.3f -> %.3f  singles %d'%(t['group'],t['name'],b,c,sum(1 for g,n in collections.Counter(lab).items() if n==1)))
for g,v in res.items(): print(g,'%.3f -> %.3f'%(np.mean([x[0] for x in v]),np.mean([x[1] for x in v])))
# true singleton segments
for t in data:
    if t['group']=='synth': continue
    cnt=collections.Counter(t['truth'][l] for l in t['labels'] if l in t['truth'])
    s=[k for k,c in cnt.items() if c==1]
    if s: print('true singletons', t['name'], s)
