import sys; sys.path.insert(0,'/tmp/study')
from lib import *
from robust_eval import subwindows
exec(open('split_variants.py').read().split("D={}")[0])
data=pickle.load(open('/tmp/study/cache2.pkl','rb'))
rows=[]
for t in data:
    if t['group']=='synth': continue
    for nm,u in subwindows(t):
        R,_=ranges(dist_series(u['P']))
        lab,k=spectral(range_affinity(R))
        rows.append((t['group'],t['name'],nm,score(u,gap_split2(lab,R,c=4)),score(u,gap_split2(lab,R,c=3))))
for g in ['dev','other']:
    d=[r[4]-r[3] for r in rows if r[0]==g]
    print(g,'versions',len(d),'c4 %.3f c3 %.3f'%(np.mean([r[3] for r in rows if r[0]==g]),np.mean([r[4] for r in rows if r[0]==g])),'diff %+.3f wins %d losses %d'%(np.mean(d),sum(x>1e-9 for x in d),sum(x<-1e-9 for x in d)))
import collections
per=collections.defaultdict(list)
for r in rows: per[r[1]].append(r[4]-r[3])
for k,v in per.items(): print('%-34s %+.3f  +%d -%d'%(k,np.mean(v),sum(x>1e-9 for x in v),sum(x<-1e-9 for x in v)))
