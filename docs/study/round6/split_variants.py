import sys; sys.path.insert(0,'/tmp/study')
from lib import *
from scipy.cluster.hierarchy import linkage, fcluster
def load2(): return pickle.load(open('/tmp/study/cache2.pkl','rb'))
def gap_split2(lab, R, c=4.0, floor=1.0, method='average', nearest='median'):
    M=len(R); Rn=R+np.diag(np.full(M,np.inf)); rec_med=np.median(Rn.min(1))
    out=-np.ones(M,int); nxt=[0]
    def rec(idx):
        if len(idx)>=3:
            sub=R[np.ix_(idx,idx)]; sn=sub+np.diag(np.full(len(idx),np.inf))
            med=np.median(sn.min(1))
            Z=linkage(squareform(sub,checks=False),method); top=Z[-1,2]
            if top>c*max(med,floor*rec_med):
                f=fcluster(Z,2,'maxclust'); rec(idx[f==1]); rec(idx[f==2]); return
        out[idx]=nxt[0]; nxt[0]+=1
    for g in np.unique(lab): rec(np.where(lab==g)[0])
    return out
D={}
data=load2()
for t in data:
    Dd=dist_series(t['P']); R,n=ranges(Dd); t['R']=R
def evaluate(fn):
    res={'dev':[],'other':[],'synth':[]}
    for t in data:
        res[t['group']].append(score(t,fn(t['R'])))
    return res
def show(name,res,detail=False):
    print('%-28s dev %.3f (min %.3f)  other %.3f (min %.3f)  synth %.3f (min %.3f)'%(name,np.mean(res['dev']),np.min(res['dev']),np.mean(res['other']),np.min(res['other']),np.mean(res['synth']),np.min(res['synth'])))
    if detail: print('   ', ' '.join('%.2f'%x for x in res['dev']),'|',' '.join('%.2f'%x for x in res['other']))
def spec(R):
    lab,k=spectral(range_affinity(R)); return lab
show('baseline',evaluate(lambda R: baseline(R)),True)
for method in ['average','complete','weighted']:
    for c in [3,4,6,8]:
        show(f'{method} c={c}',evaluate(lambda R: gap_split2(spec(R),R,c=c,method=method)),True)
