import sys; sys.path.insert(0,'/tmp/study'); 
exec(open('split_variants.py').read().split("show('baseline'")[0].replace("def load2(): return pickle.load(open('/tmp/study/cache2.pkl','rb'))","def load2(): return pickle.load(open('/tmp/study/cache2.pkl','rb'))"))
def spec_knn(R,knn):
    lab,k=spectral(range_affinity(R,knn)); return lab
show('baseline',evaluate(lambda R: baseline(R)),True)
for c in [2.5,3,3.5]:
    for method in ['average','complete']:
        show(f'{method} c={c}',evaluate(lambda R: gap_split2(spec(R),R,c=c,method=method)),True)
for knn in [1,3]:
    show(f'knn={knn} c=4',evaluate(lambda R: gap_split2(spec_knn(R,knn),R,c=4)),True)
