import sys; sys.path.insert(0,'/tmp/study')
exec(open('split_variants.py').read().split("D={}")[0])
data=pickle.load(open('/tmp/study/cache2.pkl','rb'))
def collapse(R,eps=0.01):
    M=len(R); rep=np.arange(M)
    for x in range(M):
        for y in range(x):
            if R[x,y]<eps: rep[x]=rep[y]; break
    return rep
def method(R,c=3):
    rep=collapse(R); keep=np.where(rep==np.arange(len(R)))[0]
    Rr=R[np.ix_(keep,keep)]
    lab,k=spectral(range_affinity(Rr)); lab=gap_split2(lab,Rr,c=c)
    full=np.zeros(len(R),int); pos={k_:i for i,k_ in enumerate(keep)}
    for x in range(len(R)): full[x]=lab[pos[rep[x]]]
    return full, len(R)-len(keep)
for t in data:
    R,_=ranges(dist_series(t['P']))
    lab0,k=spectral(range_affinity(R)); b=score(t,gap_split2(lab0,R,c=3))
    lab,nt=method(R)
    if nt or t['group']!='synth': print('%-6s %-36s twins %2d  c3 %.3f  collapsed %.3f'%(t['group'],t['name'],nt,b,score(t,lab)))
