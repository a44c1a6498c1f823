"""The learner: SVM (LibSVM through scikit-learn), naive Bayes, tree; single class; decisions."""

import numpy as np
import pytest
from sklearn.naive_bayes import BernoulliNB
from sklearn.svm import SVC

from playmates.domain import DomainError, Interaction, physical_domain, study_domain, study_environment
from playmates.learner import Learner, fit_model

D = study_domain()


def random_sets(n_sets, size=28, rate=0.3, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n_sets:
        o, a = rng.integers(0, 24, size), rng.integers(0, 24, size)
        y = rng.random(size) < rate
        if 0 < y.sum() < size:
            out.append((D.encode_indices(o, a), y))
    return out


def test_fast_libsvm_path_is_bit_identical_to_sklearn_svc():
    for x, y in random_sets(60):
        fast = fit_model(x, y, "svm")
        svc = SVC(kernel="linear", C=1.0).fit(x, y)
        assert np.array_equal(fast.w, (svc.dual_coef_ @ svc.support_vectors_)[0])
        assert fast.b == svc.intercept_[0]
        assert np.array_equal(fast.predict(D.pairs_x), svc.predict(D.pairs_x))
        slow = fit_model(x, y, "svm", engine="sklearn")
        assert np.array_equal(fast.w, slow.w) and fast.b == slow.b


@pytest.mark.parametrize("breakage", ["missing", "changed"])
def test_a_missing_or_changed_private_libsvm_falls_back_to_svc_with_one_warning(monkeypatch, breakage):
    """sklearn.svm._libsvm is private: when it moves, the SVM still fits, through SVC, warned once."""
    import sys
    import types
    import warnings

    import sklearn.svm

    import playmates.learner as learner

    # What `from sklearn.svm import _libsvm` finds; SVC keeps its own reference to the real one.
    monkeypatch.setattr(learner, "_LIBSVM_BROKEN", None)
    if breakage == "missing":
        monkeypatch.delattr(sklearn.svm, "_libsvm")
        monkeypatch.setitem(sys.modules, "sklearn.svm._libsvm", None)
    else:
        fake = types.SimpleNamespace(set_verbosity_wrap=lambda verbosity: None,
                                     fit=lambda x, y, *, solver_type=0: None)  # another signature
        monkeypatch.setattr(sklearn.svm, "_libsvm", fake)
    sets = random_sets(8, seed=5)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fitted = [fit_model(x, y, "svm") for x, y in sets]
    fallback = [w for w in caught if issubclass(w.category, learner.LibsvmFallbackWarning)]
    assert len(fallback) == 1, [str(w.message) for w in caught]
    assert "sklearn.svm._libsvm.fit is missing or changed" in str(fallback[0].message)
    assert "SVC" in str(fallback[0].message)
    for model, (x, y) in zip(fitted, sets):
        svc = SVC(kernel="linear", C=1.0).fit(x, y)
        assert np.array_equal(model.predict(D.pairs_x), svc.predict(D.pairs_x))
        assert np.allclose(model.w, (svc.dual_coef_ @ svc.support_vectors_)[0]) and np.isclose(model.b, svc.intercept_[0])


def test_balanced_class_weight_matches_svc_and_moves_the_boundary():
    x, y = random_sets(1, rate=0.1, seed=3)[0]
    fast = fit_model(x, y, "svm", class_weight="balanced")
    svc = SVC(kernel="linear", C=1.0, class_weight="balanced").fit(x, y)
    assert np.array_equal(fast.predict(D.pairs_x), svc.predict(D.pairs_x))
    plain = fit_model(x, y, "svm")
    assert fast.predict(D.pairs_x).sum() >= plain.predict(D.pairs_x).sum()


def test_naive_bayes_matches_bernoulli_nb():
    for x, y in random_sets(40, seed=1):
        m = fit_model(x, y, "naive-bayes")
        nb = BernoulliNB(alpha=1.0).fit(x, y)
        assert np.array_equal(m.predict(D.pairs_x), nb.predict(D.pairs_x))
        assert np.allclose(m.probability(D.pairs_x), nb.predict_proba(D.pairs_x)[:, 1])


def test_tree_learns_a_conjunction():
    env = study_environment("25%", "25%")
    m = fit_model(D.pairs_x, env.truth.ravel(), "tree")
    assert np.array_equal(m.predict(D.pairs_x), env.truth.ravel())


@pytest.mark.parametrize("classifier", ["svm", "naive-bayes", "tree"])
@pytest.mark.parametrize("label", [True, False])
def test_single_class_training_set_predicts_that_class(classifier, label):
    x = D.encode_indices(np.arange(5), np.arange(5))
    m = fit_model(x, np.full(5, label), classifier)
    assert m.kind == "constant"
    assert np.all(m.predict(D.pairs_x) == label)


def test_learner_trains_every_n_and_on_request():
    d = physical_domain()
    lr = Learner(d, train_every=4)
    acts = [str(a) for a in d.actions]
    trained = [lr.add(Interaction("small-green", acts[i], i % 2 == 0)) for i in range(8)]
    assert trained == [False, False, False, True] * 2
    assert lr.version == 2 and lr.model.examples == 8
    lr.fit()
    assert lr.version == 3


def test_learner_predictions_confidences_and_decision():
    d = physical_domain()
    lr = Learner(d)
    sound = "poke speed=fast distance=close"
    for o in ("small-green", "large-green", "small-pink", "large-pink"):
        for a in d.actions:  # the small green object sounds when poked (act50-obj25)
            lr.add(Interaction(o, str(a), o == "small-green" and a.action_type == "poke"))
    with pytest.raises(DomainError, match="no model yet"):
        lr.predictions()
    lr.fit()
    assert lr.predict("small-green", sound)
    assert not lr.predict("large-pink", sound)
    conf = lr.confidences()
    assert conf.shape == (4, 18)
    assert lr.confidence("small-green", sound) == pytest.approx(
        conf[d.object_index("small-green"), d.action_index(sound)])
    assert conf[d.object_index("small-green")].max() == conf.max()
    obj, action, c = lr.decide(np.random.default_rng(0))
    assert obj.id == "small-green" and action.action_type == "poke" and c > 0
    # only a layout without the sound-maker: no pair is predicted to sound
    assert lr.decide(layout=["large-pink"]) is None


def test_all_silent_learner_cannot_decide():
    d = physical_domain()
    lr = Learner(d)
    lr.add(Interaction("small-green", str(d.actions[0]), False))
    lr.fit()
    assert lr.decide() is None
    assert not lr.predictions().any()


def test_bad_learner_input_is_named():
    with pytest.raises(DomainError, match="empty training set"):
        Learner(D).fit()
    with pytest.raises(DomainError, match="unknown classifier"):
        Learner(D, classifier="deep")
    with pytest.raises(DomainError, match="train_every"):
        Learner(D, train_every=0)
    with pytest.raises(DomainError, match="no object"):
        Learner(D).add(Interaction("small-green", "poke speed=fast distance=close", True))
