from lib import *
from corr import series
import warnings; warnings.simplefilter('ignore')
def coh_matrix(X,R,K=2):
    """coh[i,j] = mean over k in N_K(i)\{j}, l in N_K(j)\{i}, k!=l of |corr(X_ij, X_kl)|"""
    T,M,_=X.shape
    W=(~np.isnan(X)); Z=np.nan_to_num(X)
    # use frames where pair present; approximate correlation with pairwise-complete moments
    Nn=[[k for k in np.argsort(R[i]) if k!=i][:K+1] for i in range(M)]
    C=np.zeros((M,M))
    for i in range(M):
        for j in range(i+1,M):
            oi=[k for k in Nn[i] if k!=j][:K]; oj=[k for k in Nn[j] if k!=i][:K]
            a=X[:,i,j]; vals=[]
            for k in oi:
                for l in oj:
                    if k==l: continue
                    b=X[:,k,l]; ok=~np.isnan(a)&~np.isnan(b)
                    if ok.sum()<10: continue
                    aa=a[ok]-a[ok].mean(); bb=b[ok]-b[ok].mean()
                    vals.append(abs(aa@bb)/np.sqrt((aa@aa)*(bb@bb)+1e-300))
            C[i,j]=C[j,i]=np.mean(vals) if vals else 0.0
    return C
if __name__=='__main__':
    rows=[]
    for t in load():
        D=dist_series(t['P']); R,n=ranges(D)
        res={'base':score(t,baseline(R))}; ks={'base':len(set(baseline(R)))}
        for mode in ('level','diff'):
            X=series(D,t['rate'],mode)
            for K in (2,3):
                C=coh_matrix(X,R,K); Rp=R*(1+C)
                lab=baseline(Rp); res[f'{mode[0]}{K}']=score(t,lab); ks[f'{mode[0]}{K}']=len(set(lab))
                lab,_=spectral(range_affinity(Rp)); lab=gap_split(lab,R); res[f'{mode[0]}{K}sR']=score(t,lab)
        rows.append((t['name'],res))
        print('%-18s'%t['name'][:18],' '.join('%s %.3f'%(k,v) for k,v in res.items()),'k',ks,flush=True)
    isyn=lambda n:n.startswith(('arm_','human','quad','walk'))
    for k in res:
        d=[r[k] for n,r in rows if not isyn(n)]; s=[r[k] for n,r in rows if isyn(n)]
        print('%-8s dev %.3f min %.3f | syn %.3f min %.3f'%(k,np.mean(d),np.min(d),np.mean(s),np.min(s)))
