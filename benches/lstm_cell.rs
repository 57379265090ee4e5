//! One LSTM step of a spatial edge at the `default` sizes (embedding 16 → hidden 32) over
//! 8192 rows (the pairs of a batch): our `Linear`-built [`LstmCell`] against burn's `nn::Lstm`
//! called on a one-frame sequence with its state, inference and forward + backward.
//! `cargo bench --bench lstm_cell`.

use burn::nn::{LstmConfig, LstmState};
use burn::tensor::{Distribution, Tensor};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use crowdbench::model::backend;
use crowdbench::model::lstm::LstmCell;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const ROWS: usize = 8192;
const EMBED: usize = 16;
const HIDDEN: usize = 32;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("lstm_step");
    g.throughput(Throughput::Elements(ROWS as u64));
    for (name, dev) in [
        ("inference", backend::device()),
        ("train", backend::train_device()),
    ] {
        let train = name == "train";
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let ours = LstmCell::new(&mut rng, EMBED, HIDDEN, &dev);
        let theirs = LstmConfig::new(EMBED, HIDDEN, true).init(&dev);
        let x = Tensor::<2>::random([ROWS, EMBED], Distribution::Default, &dev);
        let h = Tensor::<2>::random([ROWS, HIDDEN], Distribution::Default, &dev);
        let cell = Tensor::<2>::random([ROWS, HIDDEN], Distribution::Default, &dev);
        g.bench_function(format!("{name}/linear_cell"), |b| {
            b.iter(|| {
                let (h2, c2) = ours.forward(x.clone(), h.clone(), cell.clone());
                let s = (h2 + c2).sum();
                if train {
                    let _ = s.backward();
                } else {
                    let _ = s.into_scalar::<f32>();
                }
            })
        });
        g.bench_function(format!("{name}/burn_nn_lstm"), |b| {
            b.iter(|| {
                let state = LstmState::new(cell.clone(), h.clone());
                let (_, st) = theirs.forward(x.clone().reshape([ROWS, 1, EMBED]), Some(state));
                let s = (st.hidden + st.cell).sum();
                if train {
                    let _ = s.backward();
                } else {
                    let _ = s.into_scalar::<f32>();
                }
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
