"""pytest options of the Python module tests: the granular program the module is compared with."""
import pytest


def pytest_addoption(parser):
    parser.addoption("--granular", action="store", required=True,
                     help="path of the granular program of the same build")


@pytest.fixture(scope="session")
def granular_program(request):
    return request.config.getoption("--granular")
