//! The learning rate's cosine decay (`TrainConfig::lr_decay_to`): resumable and used.

use crowdbench::model::ModelName;

use crate::train::{an_option_changes_the_steps_and_resumes, data, tiny_config};

/// The learning rate's cosine decay depends on the epoch and batch only, so an interrupted
/// run resumes to the weights of an uninterrupted one; and it is used (other weights than at
/// the constant rate).
#[test]
fn lr_decay_resumes_to_the_same_weights_and_changes_them() {
    let (tr, va) = data();
    let mut constant = tiny_config(ModelName::Hh);
    constant.lr_decay_to = None;
    an_option_changes_the_steps_and_resumes(&constant, |c| c.lr_decay_to = Some(0.1), &tr, &va);
}
