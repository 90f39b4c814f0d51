from lib import *
from harness import variants
from tsutil import movavg, prange
from scipy.ndimage import median_filter
from sklearn.metrics import roc_auc_score
import warnings; warnings.simplefilter('ignore')
def win_sum_range(D, nwin=4):
    T=len(D); edges=np.linspace(0,T,nwin+1).astype(int)
    return sum(prange(D[a:b]) for a,b in zip(edges[:-1],edges[1:]))
tab={}
for t in variants(load()):
    D=dist_series(t['P']); R,n=ranges(D); tid=truth_ids(t)
    if t['synth'] and not t['name'].startswith('walk'): continue
    feats={'R':R,'SD':np.nanstd(D,0),'IQR':np.subtract(*np.nanpercentile(D,[75,25],axis=0))}
    for w in (0.05,0.1,0.25):
        ww=max(2,int(round(w*t['rate']))); feats[f'Rslow{w}']=prange(movavg(D,ww))
    feats['Rwin4']=win_sum_range(D,4)
    ii=np.where(tid>=0)[0]; pairs=set()
    for i in ii:
        for j in [j for j in np.argsort(R[i]) if j!=i and tid[j]>=0][:3]: pairs.add((min(i,j),max(i,j)))
    pairs=sorted(pairs); y=np.array([tid[i]==tid[j] for i,j in pairs])
    row={k:roc_auc_score(y,-np.nan_to_num(np.array([F[i,j] for i,j in pairs]),nan=1e9)) for k,F in feats.items()}
    tab[t['name']]=row
    print('%-22s'%t['name'][-22:],' '.join('%s %.3f'%(k,v) for k,v in row.items()),flush=True)
keys=list(row)
for g,f in [('dev',lambda n:':' not in n and not n.startswith('walk')),('halves',lambda n:':' in n),('walk',lambda n:n.startswith('walk'))]:
    print(g,' '.join('%s %.3f'%(k,np.mean([r[k] for n,r in tab.items() if f(n)])) for k in keys))
