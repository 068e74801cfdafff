#include "solver/optional/ifpack2_preconditioner.h"

#include <stdexcept>

#include <Ifpack2_Factory.hpp>
#include <Teuchos_ParameterListAcceptorDefaultBase.hpp>
#include <Thyra_DefaultPreconditioner.hpp>
#include <Thyra_PreconditionerFactoryBase.hpp>
#include <Thyra_TpetraLinearOp.hpp>
#include <Thyra_TpetraThyraWrappers.hpp>
#include <Tpetra_CrsMatrix.hpp>

namespace pipelay {
namespace solver_detail {

namespace {

using Teuchos::RCP;
using Matrix = Tpetra::CrsMatrix<double>;
using RowMatrix = Tpetra::RowMatrix<double>;
using Prec = Ifpack2::Preconditioner<double>;
using ThyraTpetraOp = Thyra::TpetraLinearOp<double, Matrix::local_ordinal_type,
                                            Matrix::global_ordinal_type, Matrix::node_type>;
using TpetraOperator = Tpetra::Operator<double>;

RCP<const Matrix> matrixOf(const Thyra::LinearOpSourceBase<double>& source) {
  auto op = Teuchos::rcp_dynamic_cast<const ThyraTpetraOp>(source.getOp());
  if (op.is_null()) return Teuchos::null;
  return Teuchos::rcp_dynamic_cast<const Matrix>(op->getConstTpetraOperator());
}

class ReusingIfpack2Factory : public Thyra::PreconditionerFactoryBase<double>,
                              public Teuchos::ParameterListAcceptorDefaultBase {
 public:
  ReusingIfpack2Factory(std::string type, const Teuchos::ParameterList& settings)
      : type_(std::move(type)), settings_(settings) {}

  bool isCompatible(const Thyra::LinearOpSourceBase<double>& source) const override {
    return !matrixOf(source).is_null();
  }
  RCP<Thyra::PreconditionerBase<double>> createPrec() const override {
    return Teuchos::rcp(new Thyra::DefaultPreconditioner<double>);
  }
  void initializePrec(const RCP<const Thyra::LinearOpSourceBase<double>>& source,
                      Thyra::PreconditionerBase<double>* prec,
                      const Thyra::ESupportSolveUse) const override {
    RCP<const Matrix> matrix = matrixOf(*source);
    if (matrix.is_null()) throw std::runtime_error("Ifpack2 preconditioner: not a Tpetra::CrsMatrix");
    auto& defaultPrec = Teuchos::dyn_cast<Thyra::DefaultPreconditioner<double>>(*prec);
    // Same matrix object (same graph) as last time: numeric recomputation only.
    auto current = Teuchos::rcp_dynamic_cast<const ThyraTpetraOp>(defaultPrec.getUnspecifiedPrecOp());
    if (!current.is_null()) {
      auto ifpack = Teuchos::rcp_dynamic_cast<const Prec>(current->getConstTpetraOperator());
      if (!ifpack.is_null() && ifpack->getMatrix().get() == matrix.get()) {
        RCP<Prec> nonconst = Teuchos::rcp_const_cast<Prec>(ifpack);
        // Ifpack2 13.2's AdditiveSchwarz copies the ghost rows of the overlapping matrix in
        // initialize() only, so with overlap it must be re-initialised to see the new values.
        if (type_ == "SCHWARZ") nonconst->initialize();
        nonconst->compute();
        return;
      }
    }
    RCP<Prec> ifpack = Ifpack2::Factory::create<RowMatrix>(type_, matrix);
    ifpack->setParameters(settings_);
    ifpack->initialize();
    ifpack->compute();
    auto range = Thyra::createVectorSpace<double>(ifpack->getRangeMap());
    auto domain = Thyra::createVectorSpace<double>(ifpack->getDomainMap());
    RCP<Thyra::LinearOpBase<double>> op =
        Thyra::tpetraLinearOp<double>(range, domain, Teuchos::RCP<TpetraOperator>(ifpack));
    defaultPrec.initializeUnspecified(op);
  }
  void uninitializePrec(Thyra::PreconditionerBase<double>*,
                        RCP<const Thyra::LinearOpSourceBase<double>>* source,
                        Thyra::ESupportSolveUse* use) const override {
    if (source) *source = Teuchos::null;
    if (use) *use = Thyra::SUPPORT_SOLVE_UNSPECIFIED;
  }
  void setParameterList(const RCP<Teuchos::ParameterList>& list) override {
    list->validateParameters(*getValidParameters());
    setMyParamList(list);
  }
  RCP<const Teuchos::ParameterList> getValidParameters() const override {
    static RCP<const Teuchos::ParameterList> valid =
        Teuchos::rcp(new Teuchos::ParameterList("pipelay::ReusingIfpack2Factory"));
    return valid;
  }
  std::string description() const override { return "pipelay::ReusingIfpack2Factory(" + type_ + ")"; }

 private:
  std::string type_;
  Teuchos::ParameterList settings_;
};

}  // namespace

RCP<Thyra::PreconditionerFactoryBase<double>> makeIfpack2Preconditioner(
    const std::string& type, const Teuchos::ParameterList& settings) {
  return Teuchos::rcp(new ReusingIfpack2Factory(type, settings));
}

}  // namespace solver_detail
}  // namespace pipelay
