from lib import *
from corr import series
import warnings; warnings.simplefilter('ignore')
def pcorr(a,b):
    ok=~np.isnan(a)&~np.isnan(b)
    if ok.sum()<10: return np.nan
    a=a[ok]-a[ok].mean(); b=b[ok]-b[ok].mean()
    return (a@b)/np.sqrt((a@a)*(b@b)+1e-300)
def coherence(X,R,i,j,K=2):
    oi=[k for k in np.argsort(R[i]) if k not in (i,j)][:K]
    oj=[k for k in np.argsort(R[j]) if k not in (i,j)][:K]
    vals=[abs(pcorr(X[:,i,j],X[:,k,l])) for k in oi for l in oj if k!=l]
    vals=[v for v in vals if not np.isnan(v)]
    return np.mean(vals) if vals else np.nan
if __name__=='__main__':
    from sklearn.metrics import roc_auc_score
    for t in load():
        D=dist_series(t['P']); R,n=ranges(D); tid=truth_ids(t)
        ii=np.where(tid>=0)[0]; pairs=set()
        for i in ii:
            for j in [j for j in np.argsort(R[i]) if j!=i and tid[j]>=0][:3]: pairs.add((min(i,j),max(i,j)))
        pairs=sorted(pairs); y=np.array([tid[i]==tid[j] for i,j in pairs])
        out={'R':np.array([R[i,j] for i,j in pairs])}
        for mode in ('level','diff'):
            X=series(D,t['rate'],mode)
            for K in (2,3):
                c=np.array([coherence(X,R,i,j,K) for i,j in pairs]); c=np.nan_to_num(c,nan=np.nanmean(c))
                out[f'{mode[0]}coh{K}']=c; out[f'R*(1+{mode[0]}coh{K})']=out['R']*(1+c)
        print('%-18s'%t['name'][:18],' '.join('%s %.3f'%(k,roc_auc_score(y,-v)) for k,v in out.items()),flush=True)
