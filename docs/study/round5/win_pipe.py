from lib import *
from harness import *
from tsutil import prange
import warnings; warnings.simplefilter('ignore')
def win_range(D, edges, lo=0.5, hi=99.5, minfrac=0.5):
    T,M,_=D.shape; tot=np.zeros((M,M)); cnt=np.zeros((M,M))
    for a,b in zip(edges[:-1],edges[1:]):
        X=D[a:b]; n=(~np.isnan(X)).sum(0)
        q=np.nanpercentile(X,[lo,hi],axis=0); r=q[1]-q[0]
        ok=n>=max(3,minfrac*(b-a))
        tot+=np.where(ok,r,0); cnt+=ok
    with np.errstate(all='ignore'): out=tot/cnt
    return out, cnt
def R_from(Rw, cnt, Rglob):
    # pairs with no valid window: fall back to the global rule (big)
    R=Rw.copy(); bad=(cnt==0)|np.isnan(R)
    np.fill_diagonal(bad,False)
    big=10*np.nanmax(np.where(bad,np.nan,R))
    R[bad]=big; np.fill_diagonal(R,0); 
    # keep the global 'too few common samples' rule
    return R
def edges_n(T,n): return np.linspace(0,T,n+1).astype(int)
def edges_s(T,rate,sec):
    w=max(5,int(round(sec*rate))); n=max(1,int(round(T/w))); return edges_n(T,n)
if __name__=='__main__':
    rows=[]
    for t in variants(load()):
        D=dist_series(t['P']); R,n=ranges(D); T=len(D)
        res={'base':score(t,baseline(R))}
        for nm,ed in [('n2',edges_n(T,2)),('n4',edges_n(T,4)),('n8',edges_n(T,8)),('1s',edges_s(T,t['rate'],1)),('2s',edges_s(T,t['rate'],2)),('4s',edges_s(T,t['rate'],4))]:
            Rw,cnt=win_range(D,ed); Rw=R_from(Rw,cnt,R)
            Rw[R>=10*np.nanmax(R[R<np.nanmax(R)])*0.999]=R[R>=10*np.nanmax(R[R<np.nanmax(R)])*0.999]
            res[nm]=score(t,baseline(Rw))
        rows.append((t['name'],res))
        print('%-22s'%t['name'][-22:],'T %5d'%T,' '.join('%s %.3f'%(k,v) for k,v in res.items()),flush=True)
    summarize(rows,list(res))
    import pickle; pickle.dump(rows,open('/tmp/study/win_rows.pkl','wb'))
