"""pytest options of the MPI tests: the granular program under test."""
import pytest


def pytest_addoption(parser):
    parser.addoption("--granular", action="store", required=True,
                     help="path of the granular program (the build's compare/granular)")


@pytest.fixture(scope="session")
def granular(request):
    return request.config.getoption("--granular")
